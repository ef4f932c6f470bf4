// `ankletune fit-lut` end to end through the built binary: the files it
// writes, and for each bad input of issue 4 a clear message, exit status 1
// and no output directory. Skips when the binary has not been built.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <sys/wait.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "datasets/atomic_file.h"
#include "datasets/sweep_io.h"
#include "tests/ident/lut_test_sweeps.h"

namespace ankletune::ident {
namespace {

namespace fs = std::filesystem;

struct CliRun {
  int status = -1;
  std::string output;
};

class FitLutCli : public ::testing::Test {
 protected:
  void SetUp() override {
    binary_ = fs::path(ANKLETUNE_BINARY_DIR) / "app" / "ankletune";
    if (!fs::exists(binary_)) GTEST_SKIP() << "no " << binary_ << " (build target ankletune)";
    dir_ = fs::temp_directory_path() /
           ("fit_lut_cli_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    if (!dir_.empty()) fs::remove_all(dir_);
  }
  CliRun Invoke(const std::string& args) {
    const fs::path log = dir_ / "log.txt";
    const std::string cmd = binary_.string() + " fit-lut " + args + " > " + log.string() + " 2>&1";
    CliRun r;
    const int raw = std::system(cmd.c_str());
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.output = datasets::ReadFile(log);
    return r;
  }
  fs::path WriteSweep(const std::string& name, const datasets::CalibrationSweep& s) {
    const fs::path p = dir_ / name;
    datasets::WriteSweep(p, s);
    return p;
  }
  void ExpectFailure(const std::string& args, const std::string& message) {
    const CliRun r = Invoke(args + " --out " + (dir_ / "out").string());
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("ankletune fit-lut: error:"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out"));
  }
  fs::path binary_, dir_;
};

TEST_F(FitLutCli, WritesAllFilesAndCountsNanRows) {
  auto s = testing::MakeSweep(testing::AcceptanceSweepOptions(6000, 8));
  for (size_t i = 50; i < 6000; i += 500) s.moment_nm[i] = std::numeric_limits<double>::quiet_NaN();
  const fs::path a = WriteSweep("a.csv", s);
  const fs::path b = WriteSweep("b.csv", testing::MakeSweep(testing::AcceptanceSweepOptions(4000, 9)));
  const CliRun r = Invoke(a.string() + " " + b.string() + " --out " + (dir_ / "out").string() +
                       " --grid 12x10 --robust cauchy");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("fit-lut: "), std::string::npos);  // progress lines
  for (const char* f : {"lut.json", "lut1.csv", "lut2.csv", "lut3.csv", "fit_report.json"})
    EXPECT_TRUE(fs::exists(dir_ / "out" / f)) << f;
  const auto rep = nlohmann::json::parse(datasets::ReadFile(dir_ / "out" / "fit_report.json"));
  EXPECT_EQ(rep["n_nan_rows"].get<int>(), 12);
  EXPECT_EQ(rep["n_samples"].get<int>(), 10000 - 12);
  EXPECT_EQ(rep["robust_loss"].get<std::string>(), "cauchy");
  EXPECT_EQ(rep["grid"][0].get<int>(), 12);
  EXPECT_EQ(rep["inputs"].size(), 2u);
}

TEST_F(FitLutCli, TooFewSamplesForTheGrid) {
  const fs::path p = WriteSweep("s.csv", testing::MakeSweep(testing::AcceptanceSweepOptions(300, 1)));
  ExpectFailure(p.string() + " --grid 24x24", "too few samples for the grid");
}

TEST_F(FitLutCli, ZeroWidthDomain) {
  auto s = testing::MakeSweep(testing::AcceptanceSweepOptions(2000, 1));
  for (auto& q : s.ankle_angle_rad) q = 0.1;
  ExpectFailure(WriteSweep("s.csv", s).string() + " --grid 8x8", "ankle angle domain has zero width");
}

TEST_F(FitLutCli, NonMonotoneData) {
  auto o = testing::AcceptanceSweepOptions(4000, 2);
  o.outlier_fraction = 0.0;
  auto s = datasets::synth::GenerateSweep([](double x, double q) { return testing::TruthMoment(-x, q); }, o);
  ExpectFailure(WriteSweep("s.csv", s).string() + " --grid 8x8", "non-monotone in motor position");
}

TEST_F(FitLutCli, ConflictingUnits) {
  const fs::path good = WriteSweep("good.csv", testing::MakeSweep(testing::AcceptanceSweepOptions(2000, 1)));
  std::string text = datasets::ReadFile(good);
  text.replace(text.find("ankle_angle_deg"), std::string("ankle_angle_deg").size(), "ankle_angle_rad");
  datasets::WriteFileAtomic(dir_ / "rad.csv", text);
  ExpectFailure(good.string() + " " + (dir_ / "rad.csv").string() + " --grid 8x8", "expected 'deg'");
}

TEST_F(FitLutCli, BadGridAndLoss) {
  const fs::path p = WriteSweep("s.csv", testing::MakeSweep(testing::AcceptanceSweepOptions(2000, 1)));
  ExpectFailure(p.string() + " --grid 24by24", "--grid '24by24'");
  ExpectFailure(p.string() + " --grid 40x8", "out of range");
  ExpectFailure(p.string() + " --robust l1", "--robust 'l1'");
}

}  // namespace
}  // namespace ankletune::ident
