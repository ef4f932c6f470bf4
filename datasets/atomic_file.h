// Writing outputs without ever leaving a partial file behind.
//
// Every result is written to a temporary sibling ("<name>.tmp.<pid>") and
// renamed over the target only when complete, so a crash or kill -9 leaves
// either the old file or the new one. Directories work the same way: build
// the whole tree in a temporary sibling, then Commit() renames it in place.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

namespace ankletune::datasets {

// Writes `content` to `path` atomically (temp file, fsync, rename).
// Throws InputError naming the path on failure.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

// Reads a whole file; throws InputError naming the path if it cannot be read.
std::string ReadFile(const std::filesystem::path& path);

// A directory built under a temporary name and renamed into place by
// Commit(). If destroyed without Commit(), the temporary tree is removed.
// An existing target directory is replaced only at Commit(), which also
// writes the manifest (kManifestName) listing every file of the tree;
// whether the target may be replaced at all is OutputGuard's decision,
// taken before the command runs (datasets/output_guard.h).
class AtomicDirectory {
 public:
  explicit AtomicDirectory(std::filesystem::path target);
  ~AtomicDirectory();
  AtomicDirectory(const AtomicDirectory&) = delete;
  AtomicDirectory& operator=(const AtomicDirectory&) = delete;

  // Where to write the files while building.
  const std::filesystem::path& staging() const { return staging_; }
  void Commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

}  // namespace ankletune::datasets
