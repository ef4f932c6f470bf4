// OutputGuard (issue 20): outputs overlapping inputs are refused naming both,
// an existing output directory is replaced only while it holds nothing but
// the files its manifest lists, and AtomicDirectory writes that manifest.
#include "datasets/output_guard.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"

namespace ankletune::datasets {
namespace {

namespace fs = std::filesystem;

class OutputGuardTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("output_guard_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "session");
    std::ofstream(dir_ / "session" / "session.toml") << "x";
    std::ofstream(dir_ / "sweep.csv") << "x";
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string ErrorOf(const OutputGuard& g) {
    try {
      g.Check();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(OutputGuardTest, OutputEqualInsideOrContainingAnInputIsRefusedNamingBoth) {
  const fs::path s = dir_ / "session";
  EXPECT_NE(ErrorOf(OutputGuard().Input(s, "session").OutputDirectory("--out", s))
                .find("is the same path as the session"), std::string::npos);
  // Spelled differently, the same place.
  EXPECT_NE(ErrorOf(OutputGuard().Input(s, "session").OutputDirectory("--out", dir_ / "session/../session/"))
                .find("is the same path"), std::string::npos);
  EXPECT_NE(ErrorOf(OutputGuard().Input(s, "session").OutputDirectory("--out", s / "results"))
                .find("lies inside the session"), std::string::npos);
  const std::string contains =
      ErrorOf(OutputGuard().Input(dir_ / "sweep.csv", "sweep").OutputDirectory("--out", dir_));
  EXPECT_NE(contains.find("contains the sweep '" + (dir_ / "sweep.csv").string() + "'"), std::string::npos)
      << contains;
  EXPECT_NE(contains.find("--out '" + dir_.string() + "'"), std::string::npos) << contains;
  // A sibling is fine, and --force does not lift an overlap.
  EXPECT_EQ(ErrorOf(OutputGuard().Input(s, "session").OutputDirectory("--out", dir_ / "session2")), "");
  EXPECT_NE(ErrorOf(OutputGuard(true).Input(s, "session").OutputDirectory("--out", s)), "");
}

TEST_F(OutputGuardTest, TwoOutputsMustNotOverlap) {
  EXPECT_NE(ErrorOf(OutputGuard().OutputDirectory("--out", dir_ / "o").OutputFile("--report", dir_ / "o" / "r.json"))
                .find("contains the output --report"), std::string::npos);
}

TEST_F(OutputGuardTest, ExistingDirectoryIsReplacedOnlyWhenItsManifestListsEverything) {
  const fs::path out = dir_ / "out";
  {
    AtomicDirectory d(out);
    std::ofstream(d.staging() / "analysis.json") << "{}";
    fs::create_directories(d.staging() / "figures");
    std::ofstream(d.staging() / "figures" / "a.svg") << "<svg/>";
    d.Commit();
  }
  ASSERT_TRUE(fs::exists(out / kManifestName));
  EXPECT_TRUE(ForeignFiles(out).empty());
  EXPECT_EQ(ErrorOf(OutputGuard().OutputDirectory("--out", out)), "");
  std::ofstream(out / "figures" / "notes.txt") << "mine";
  ASSERT_EQ(ForeignFiles(out), std::vector<std::string>{"figures/notes.txt"});
  EXPECT_NE(ErrorOf(OutputGuard().OutputDirectory("--out", out))
                .find("holds 1 file(s) no ankletune command wrote there (figures/notes.txt)"),
            std::string::npos);
  EXPECT_EQ(ErrorOf(OutputGuard(true).OutputDirectory("--out", out)), "");
  // Without a manifest every file is foreign; an empty directory is not.
  fs::remove(out / kManifestName);
  EXPECT_EQ(ForeignFiles(out).size(), 3u);
  fs::create_directories(dir_ / "empty");
  EXPECT_EQ(ErrorOf(OutputGuard().OutputDirectory("--out", dir_ / "empty")), "");
  // A claim on the whole tree (a `run` stage being written).
  std::ofstream(out / kManifestName) << "stage\n*\n";
  EXPECT_TRUE(ForeignFiles(out).empty());
}

TEST_F(OutputGuardTest, FileAndDirectoryKindsAreNotSwapped) {
  EXPECT_NE(ErrorOf(OutputGuard().OutputDirectory("--out", dir_ / "sweep.csv"))
                .find("is an existing file, not a directory"), std::string::npos);
  EXPECT_NE(ErrorOf(OutputGuard().OutputFile("--out", dir_ / "session"))
                .find("is an existing directory, expected a file path"), std::string::npos);
  // Keeping directories (tune) accept foreign files.
  std::ofstream(dir_ / "session" / "notes.txt") << "mine";
  EXPECT_EQ(ErrorOf(OutputGuard().OutputDirectoryKeepingFiles("--out", dir_ / "session")), "");
}

}  // namespace
}  // namespace ankletune::datasets
