#include "datasets/atomic_file.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "datasets/input_error.h"

namespace ankletune::datasets {
namespace {
namespace fs = std::filesystem;

fs::path FreshDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("ankletune_atomic_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(AtomicFileTest, WritesAndReplacesWholeFile) {
  const fs::path dir = FreshDir("replace");
  const fs::path file = dir / "out.json";
  WriteFileAtomic(file, "first");
  WriteFileAtomic(file, "second, longer");
  EXPECT_EQ(ReadFile(file), "second, longer");
  // No temporary sibling survives.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(AtomicFileTest, ReadOfMissingFileNamesIt) {
  try {
    ReadFile("/nonexistent/ankletune/file.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/ankletune/file.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no such file"), std::string::npos);
  }
}

TEST(AtomicDirectoryTest, UncommittedDirectoryLeavesNothing) {
  const fs::path dir = FreshDir("dir_abort");
  const fs::path target = dir / "session";
  {
    AtomicDirectory out(target);
    WriteFileAtomic(out.staging() / "a.csv", "x");
  }
  EXPECT_FALSE(fs::exists(target));
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AtomicDirectoryTest, CommitReplacesExistingDirectory) {
  const fs::path dir = FreshDir("dir_commit");
  const fs::path target = dir / "session";
  fs::create_directories(target);
  WriteFileAtomic(target / "old.csv", "old");
  AtomicDirectory out(target);
  WriteFileAtomic(out.staging() / "new.csv", "new");
  out.Commit();
  EXPECT_FALSE(fs::exists(target / "old.csv"));
  EXPECT_EQ(ReadFile(target / "new.csv"), "new");
}

}  // namespace
}  // namespace ankletune::datasets
