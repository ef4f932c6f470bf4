#include "datasets/output_guard.h"

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>

#include "datasets/input_error.h"

namespace ankletune::datasets {
namespace fs = std::filesystem;

namespace {

constexpr size_t kMaxNamedForeign = 5;

fs::path Resolve(const fs::path& p) {
  std::error_code ec;
  fs::path r = fs::weakly_canonical(fs::absolute(p, ec), ec);
  if (ec) r = fs::absolute(p).lexically_normal();
  // "dir/" and "dir" are the same place.
  if (!r.has_filename() && r.has_parent_path() && r != r.root_path()) r = r.parent_path();
  return r;
}

// True when `inner` is `outer` or lies below it.
bool Within(const fs::path& inner, const fs::path& outer) {
  auto i = inner.begin();
  for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
    if (i == inner.end() || *i != *o) return false;
  }
  return true;
}

std::string Quote(const fs::path& p) { return "'" + p.string() + "'"; }

std::vector<std::string> AllFiles(const fs::path& dir) {
  std::vector<std::string> files;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_directory(ec)) continue;
    files.push_back(fs::relative(it->path(), dir, ec).generic_string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

}  // namespace

std::vector<std::string> ForeignFiles(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return {};
  std::set<std::string> listed;
  bool whole_tree = false;
  const fs::path manifest = dir / kManifestName;
  if (fs::is_regular_file(manifest, ec)) {
    std::ifstream in(manifest);
    std::string line;
    std::getline(in, line);  // the writer
    while (std::getline(in, line)) {
      if (line == "*") whole_tree = true;
      if (!line.empty()) listed.insert(line);
    }
  }
  std::vector<std::string> foreign;
  if (whole_tree) return foreign;
  for (const auto& f : AllFiles(dir)) {
    if (f != kManifestName && listed.count(f) == 0) foreign.push_back(f);
  }
  return foreign;
}

std::string ManifestFor(const fs::path& dir) {
  std::string text = "ankletune output directory: replaced only while it holds nothing but these files\n";
  for (const auto& f : AllFiles(dir)) {
    if (f != kManifestName) text += f + "\n";
  }
  return text;
}

OutputGuard& OutputGuard::Add(std::string label, const fs::path& path, Path::Kind kind) {
  if (!path.empty()) paths_.push_back({std::move(label), path, Resolve(path), kind});
  return *this;
}

OutputGuard& OutputGuard::Input(const fs::path& path, std::string what) {
  return Add(std::move(what), path, Path::kInput);
}
OutputGuard& OutputGuard::OutputDirectory(std::string option, const fs::path& path) {
  return Add(std::move(option), path, Path::kDirectory);
}
OutputGuard& OutputGuard::OutputFile(std::string option, const fs::path& path) {
  return Add(std::move(option), path, Path::kFile);
}
OutputGuard& OutputGuard::OutputDirectoryKeepingFiles(std::string option, const fs::path& path) {
  return Add(std::move(option), path, Path::kKeepingDirectory);
}

void OutputGuard::Check() const {
  for (size_t i = 0; i < paths_.size(); ++i) {
    const Path& out = paths_[i];
    if (out.kind == Path::kInput) continue;
    for (size_t j = 0; j < paths_.size(); ++j) {
      if (i == j) continue;
      const Path& other = paths_[j];
      // Each pair of outputs once.
      if (other.kind != Path::kInput && j < i) continue;
      const std::string where = out.label + " " + Quote(out.given);
      const std::string them = other.label + " " + Quote(other.given);
      const char* what = other.kind == Path::kInput ? "" : "output ";
      if (out.resolved == other.resolved) {
        throw InputError(where + " is the same path as the " + what + them +
                         ": refusing to write over it (choose another output)");
      }
      if (Within(other.resolved, out.resolved)) {
        throw InputError(where + " contains the " + what + them +
                         ": refusing to replace it (choose an output outside it)");
      }
      if (Within(out.resolved, other.resolved)) {
        throw InputError(where + " lies inside the " + what + them +
                         ": refusing to write into it (choose an output outside it)");
      }
    }
    std::error_code ec;
    const bool exists = fs::exists(out.given, ec);
    if (!exists) continue;
    const bool is_dir = fs::is_directory(out.given, ec);
    if (out.kind == Path::kFile && is_dir) {
      throw InputError(out.label + " " + Quote(out.given) +
                       " is an existing directory, expected a file path");
    }
    if (out.kind != Path::kFile && !is_dir) {
      throw InputError(out.label + " " + Quote(out.given) +
                       " is an existing file, not a directory: refusing to replace it by one");
    }
    if (out.kind == Path::kDirectory && !force_) {
      const std::vector<std::string> foreign = ForeignFiles(out.given);
      if (!foreign.empty()) {
        std::ostringstream os;
        os << out.label << " " << Quote(out.given) << " holds " << foreign.size()
           << " file(s) no ankletune command wrote there (";
        for (size_t k = 0; k < foreign.size() && k < kMaxNamedForeign; ++k) {
          os << (k ? ", " : "") << foreign[k];
        }
        if (foreign.size() > kMaxNamedForeign) os << ", ...";
        os << "): refusing to replace it; choose a new directory or pass --force";
        throw InputError(os.str());
      }
    }
  }
}

}  // namespace ankletune::datasets
