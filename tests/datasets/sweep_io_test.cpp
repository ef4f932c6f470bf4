#include "datasets/sweep_io.h"

#include <gtest/gtest.h>

#include <cmath>

#include "datasets/input_error.h"
#include "datasets/session.h"
#include "datasets/units.h"
#include "tests/datasets/dataset_test_util.h"

namespace ankletune::datasets {
namespace {

using testing::ScratchDir;
using testing::WriteText;

// Half the last written decimal: 4 in mm, deg and N·m, 6 in s.
constexpr double kPositionTolerance_m = 0.5e-7 + 1e-12;
constexpr double kAngleTolerance_rad = units::DegToRad(0.5e-4) + 1e-12;
constexpr double kMomentTolerance_nm = 0.5e-4 + 1e-12;
constexpr double kTimeTolerance_s = 0.5e-6 + 1e-12;
constexpr double kExact = 0.0;

CalibrationSweep MakeSweep(size_t n) {
  CalibrationSweep s;
  for (size_t i = 0; i < n; ++i) {
    const double t = 0.01 * static_cast<double>(i);
    s.time_s.push_back(t);
    s.motor_position_m.push_back(0.02 + 0.01 * std::sin(3.0 * t));
    s.ankle_angle_rad.push_back(0.2 * std::sin(0.7 * t));
    s.moment_nm.push_back(40.0 * std::sin(3.0 * t) - 12.5 * std::cos(0.7 * t));
    s.branch.push_back(std::cos(3.0 * t) > 0 ? SweepBranch::kLoading : SweepBranch::kUnloading);
  }
  return s;
}

TEST(SweepIoTest, RoundTripWithBranchAndNaNRows) {
  ScratchDir tmp;
  CalibrationSweep s = MakeSweep(300);
  s.moment_nm[10] = kNaN;
  s.ankle_angle_rad[20] = kNaN;
  s.branch[30] = SweepBranch::kUnknown;
  WriteSweep(tmp.path() / "sweep.csv", s);
  SweepReadReport report;
  const CalibrationSweep r = ReadSweep(tmp.path() / "sweep.csv", &report);
  ASSERT_EQ(r.size(), s.size());
  EXPECT_EQ(report.rows, 300u);
  EXPECT_EQ(report.nan_rows, 2u);
  // Header is line 1, so row i is on line i + 2.
  EXPECT_EQ(report.nan_row_lines, (std::vector<size_t>{12, 22}));
  EXPECT_TRUE(report.has_branch);
  for (size_t i = 0; i < s.size(); ++i) {
    EXPECT_NEAR(r.time_s[i], s.time_s[i], kTimeTolerance_s);
    EXPECT_NEAR(r.motor_position_m[i], s.motor_position_m[i], kPositionTolerance_m);
    if (i == 20) {
      EXPECT_TRUE(std::isnan(r.ankle_angle_rad[i]));
    } else {
      EXPECT_NEAR(r.ankle_angle_rad[i], s.ankle_angle_rad[i], kAngleTolerance_rad);
    }
    if (i == 10) {
      EXPECT_TRUE(std::isnan(r.moment_nm[i]));
    } else {
      EXPECT_NEAR(r.moment_nm[i], s.moment_nm[i], kMomentTolerance_nm);
    }
    EXPECT_EQ(r.branch[i], s.branch[i]) << i;
  }
  EXPECT_EQ(r.source, (tmp.path() / "sweep.csv").string());
}

TEST(SweepIoTest, WithoutBranchColumn) {
  ScratchDir tmp;
  WriteText(tmp.path() / "s.csv",
            "time_s,motor_position_mm,ankle_angle_deg,moment_nm\n"
            "0,10,1,2\n0.1,11,2,3\n0.2,12,3,4\n0.3,13,4,5\n");
  SweepReadReport report;
  SweepReadOptions opt;
  opt.min_rows = 4;
  const CalibrationSweep r = ReadSweep(tmp.path() / "s.csv", &report, opt);
  EXPECT_FALSE(report.has_branch);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_NEAR(r.motor_position_m[2], 0.012, 1e-15);
  EXPECT_NEAR(r.ankle_angle_rad[3], 4.0 * units::kPi / 180.0, 1e-15);
  EXPECT_NEAR(r.moment_nm[0], 2.0, kExact);
  EXPECT_EQ(r.branch[0], SweepBranch::kUnknown);
  // Without a known branch, the writer leaves the column out.
  EXPECT_EQ(FormatSweepCsv(r).substr(0, 51), "time_s,motor_position_mm,ankle_angle_deg,moment_nm\n");
}

class SweepValidationTest : public ::testing::Test {
 protected:
  std::filesystem::path Write(const std::string& text) {
    const auto p = tmp_.path() / "sweep.csv";
    WriteText(p, text);
    return p;
  }
  ScratchDir tmp_;
};

TEST_F(SweepValidationTest, MissingFileAndColumn) {
  EXPECT_INPUT_ERROR(ReadSweep(tmp_.path() / "none.csv"), "none.csv: missing file");
  EXPECT_INPUT_ERROR(ReadSweep(Write("time_s,motor_position_mm,moment_nm\n0,1,2\n")),
                     "missing column 'ankle_angle_deg'");
}

TEST_F(SweepValidationTest, WrongUnit) {
  EXPECT_INPUT_ERROR(
      ReadSweep(Write("time_s,motor_position_m,ankle_angle_deg,moment_nm\n0,1,2,3\n")),
      "sweep.csv:1: column 2 'motor_position_m': unit 'm', expected 'mm'");
}

TEST_F(SweepValidationTest, NonNumericCellAndBadBranch) {
  EXPECT_INPUT_ERROR(
      ReadSweep(Write("time_s,motor_position_mm,ankle_angle_deg,moment_nm\n0,1,2,3\n0.1,1,x,3\n")),
      "sweep.csv:3: column 'ankle_angle_deg': 'x' is not a number");
  EXPECT_INPUT_ERROR(
      ReadSweep(Write("time_s,motor_position_mm,ankle_angle_deg,moment_nm,branch\n0,1,2,3,up\n")),
      "sweep.csv:2: column 'branch': 'up', expected 'loading', 'unloading' or empty");
}

TEST_F(SweepValidationTest, TimeMustIncreaseAmongRowsThatHaveOne) {
  std::string text = "time_s,motor_position_mm,ankle_angle_deg,moment_nm\n";
  for (int i = 0; i < 12; ++i) text += std::to_string(0.1 * i) + ",1,2,3\n";
  text += ",1,2,3\n";  // a NaN time: a NaN row, not an error
  text += "0.5,1,2,3\n";
  EXPECT_INPUT_ERROR(ReadSweep(Write(text)), "sweep.csv:15: column 'time_s': time stamp 0.5",
                     "not after 1.1 (line 13)");
}

TEST_F(SweepValidationTest, TooFewCompleteRows) {
  std::string text = "time_s,motor_position_mm,ankle_angle_deg,moment_nm\n";
  for (int i = 0; i < 12; ++i) text += std::to_string(0.1 * i) + (i < 3 ? ",1,2,3\n" : ",1,,3\n");
  SweepReadReport report;
  EXPECT_INPUT_ERROR(ReadSweep(Write(text), &report),
                     "sweep.csv: 3 complete rows (without NaN) of 12, expected at least 10");
}

}  // namespace
}  // namespace ankletune::datasets
