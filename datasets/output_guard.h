// One rule for every command's outputs: nothing the user did not ask to
// replace is changed or deleted.
//
//   OutputGuard g(force);
//   g.Input(session_dir).OutputDirectory("--out", out_dir);
//   g.Check();            // throws InputError before anything runs
//   ... AtomicDirectory(out_dir) ... Commit();   // writes the manifest
//
// Check() refuses, naming both paths:
//  - an output equal to an input, inside an input directory, or containing
//    an input (after resolving symlinks and "..");
//  - two outputs that overlap the same way;
//  - an output file whose path is an existing directory, an output directory
//    whose path is an existing non-directory;
//  - an existing output directory that holds anything but what an ankletune
//    command wrote there: the files listed in its manifest (kManifestName,
//    written by AtomicDirectory::Commit). --force (force = true) lifts this
//    last refusal only; the overlap refusals have no override.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace ankletune::datasets {

// Hidden file at the top of every output directory AtomicDirectory commits:
// a first line naming the writer, then one relative path per line. A line
// "*" claims the whole tree (a `run` stage still being written).
inline constexpr const char* kManifestName = ".ankletune-output";

// Files (relative, generic form) under `dir` that no manifest there lists;
// empty when `dir` is missing, empty, or wholly ankletune's.
std::vector<std::string> ForeignFiles(const std::filesystem::path& dir);

// The manifest text for the tree under `dir` as it stands now.
std::string ManifestFor(const std::filesystem::path& dir);

class OutputGuard {
 public:
  explicit OutputGuard(bool force = false) : force_(force) {}

  OutputGuard& Input(const std::filesystem::path& path, std::string what = "input");
  OutputGuard& OutputDirectory(std::string option, const std::filesystem::path& path);
  OutputGuard& OutputFile(std::string option, const std::filesystem::path& path);
  // An output directory the command adds to without deleting (tune keeps
  // foreign files): overlap and type checks only.
  OutputGuard& OutputDirectoryKeepingFiles(std::string option, const std::filesystem::path& path);

  void Check() const;

 private:
  struct Path {
    std::string label;  // "--out", "input", ...
    std::filesystem::path given;
    std::filesystem::path resolved;
    enum Kind { kInput, kDirectory, kFile, kKeepingDirectory } kind;
  };
  OutputGuard& Add(std::string label, const std::filesystem::path& path, Path::Kind kind);

  bool force_;
  std::vector<Path> paths_;
};

}  // namespace ankletune::datasets
