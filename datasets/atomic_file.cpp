#include "datasets/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

#include "datasets/input_error.h"
#include "datasets/output_guard.h"

namespace ankletune::datasets {
namespace fs = std::filesystem;

namespace {

std::string TempSibling(const fs::path& path) {
  return path.string() + ".tmp." + std::to_string(::getpid());
}

}  // namespace

void WriteFileAtomic(const fs::path& path, std::string_view content) {
  if (path.has_parent_path()) {
    std::error_code ec;
    fs::create_directories(path.parent_path(), ec);
    if (ec) {
      throw InputError(path.parent_path().string() + ": cannot create directory: " + ec.message());
    }
  }
  const std::string tmp = TempSibling(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw InputError(path.string() + ": cannot write: " + std::strerror(errno));
  }
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw InputError(path.string() + ": write failed: " + why);
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw InputError(path.string() + ": write failed: " + why);
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw InputError(path.string() + ": cannot rename into place: " + why);
  }
}

std::string ReadFile(const fs::path& path) {
  std::error_code ec;
  // An ifstream opens a directory and reads it as empty: the reader after it
  // would then blame the content ("missing table [subject]").
  if (fs::is_directory(path, ec)) {
    throw InputError(path.string() + ": is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError(path.string() + ": cannot open file (" +
                     (fs::exists(path) ? "permission denied" : "no such file") + ")");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

AtomicDirectory::AtomicDirectory(fs::path target)
    : target_(std::move(target)), staging_(TempSibling(target_)) {
  std::error_code ec;
  fs::remove_all(staging_, ec);
  fs::create_directories(staging_, ec);
  if (ec) {
    throw InputError(target_.string() + ": cannot create output directory: " + ec.message());
  }
}

AtomicDirectory::~AtomicDirectory() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void AtomicDirectory::Commit() {
  // The manifest lets the next run (datasets/output_guard.h) tell this
  // directory from one holding the user's own files.
  WriteFileAtomic(staging_ / kManifestName, ManifestFor(staging_));
  std::error_code ec;
  const fs::path old = target_.string() + ".old." + std::to_string(::getpid());
  const bool had_target = fs::exists(target_);
  if (had_target) {
    fs::rename(target_, old, ec);
    if (ec) throw InputError(target_.string() + ": cannot replace: " + ec.message());
  }
  fs::rename(staging_, target_, ec);
  if (ec) {
    if (had_target) fs::rename(old, target_);
    throw InputError(target_.string() + ": cannot rename into place: " + ec.message());
  }
  committed_ = true;
  if (had_target) fs::remove_all(old, ec);
}

}  // namespace ankletune::datasets
