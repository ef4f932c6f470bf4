// The public walking recordings that the real-data tests read: the folder
// ANKLETUNE_REALDATA_DIR (../shared/realdata beside the project root, read
// in place, never copied into the repository; README.md "Test data" says
// what it holds and where it comes from). A test that needs one of them
// starts with ANKLETUNE_REQUIRE_REALDATA(path): where the file is absent the
// test is skipped with one message that names the file, the folder and how
// to point the build at another copy, so a clone without ../shared passes
// every other test and says plainly which ones it could not run.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace ankletune::test {

// A recording in the real-data folder, by its file name.
inline std::filesystem::path RealDataFile(const std::string& name) {
  return std::filesystem::path(ANKLETUNE_REALDATA_DIR) / name;
}

// Empty when `file` exists; otherwise the reason the test cannot run.
inline std::string RealDataMissing(const std::filesystem::path& file) {
  if (std::filesystem::exists(file)) return {};
  const std::filesystem::path dir(ANKLETUNE_REALDATA_DIR);
  std::string why = "real recording absent: " + file.string();
  why += std::filesystem::is_directory(dir)
             ? " (the folder " + dir.string() + " exists but lacks it)"
             : " (no folder " + dir.string() + ")";
  why += "; the real-data tests read the public recordings of ../shared/realdata "
         "(README.md, \"Test data\"); configure with -DANKLETUNE_REALDATA_DIR=DIR to "
         "use a copy elsewhere";
  return why;
}

}  // namespace ankletune::test

// Skips the calling test (from its body, or from a helper whose caller does
// nothing after it) when the recording is absent.
#define ANKLETUNE_REQUIRE_REALDATA(file)                                          \
  do {                                                                            \
    const std::string ankletune_missing_ = ::ankletune::test::RealDataMissing(file); \
    if (!ankletune_missing_.empty()) GTEST_SKIP() << ankletune_missing_;          \
  } while (0)
