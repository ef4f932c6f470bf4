#include "datasets/session_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "datasets/example_session.h"
#include "datasets/input_error.h"
#include "datasets/units.h"
#include "tests/datasets/dataset_test_util.h"

namespace ankletune::datasets {
namespace {

namespace fs = std::filesystem;
using testing::Line;
using testing::ReplaceInFile;
using testing::ScratchDir;
using testing::WriteText;

// Half the last decimal the writers use (6 in s, 4 in deg and N·m, 3 in mm
// and deg/s, 2 in N), plus rounding of the conversion.
constexpr double kTimeTolerance_s = 0.5e-6 + 1e-12;
constexpr double kAngleTolerance_rad = units::DegToRad(0.5e-4) + 1e-12;
constexpr double kPositionTolerance_m = 0.5e-6 + 1e-12;
constexpr double kMomentTolerance_nm = 0.5e-4 + 1e-12;
constexpr double kGyroTolerance_rad_per_s = units::DegToRad(0.5e-3) + 1e-12;
constexpr double kForceTolerance_n = 0.5e-2 + 1e-9;

ExampleSessionOptions NoGaps() {
  ExampleSessionOptions o;
  o.with_gaps = false;
  return o;
}

void ExpectNearOrBothNaN(double a, double b, double tol, const char* what, size_t i) {
  if (std::isnan(b)) {
    EXPECT_TRUE(std::isnan(a)) << what << " " << i;
  } else {
    ASSERT_NEAR(a, b, tol) << what << " " << i;
  }
}

TEST(SessionIoTest, RoundTripKeepsEveryChannelWithinFilePrecision) {
  ScratchDir tmp;
  const Session made = MakeExampleSession(NoGaps());
  WriteSession(tmp.path() / "s", made);
  const Session read = ReadSession(tmp.path() / "s");

  ASSERT_EQ(read.prosthesis.size(), made.prosthesis.size());
  for (size_t i = 0; i < made.prosthesis.size(); ++i) {
    ASSERT_NEAR(read.prosthesis.time_s[i], made.prosthesis.time_s[i], kTimeTolerance_s);
    ASSERT_NEAR(read.prosthesis.ankle_angle_rad[i], made.prosthesis.ankle_angle_rad[i],
                kAngleTolerance_rad);
    ASSERT_NEAR(read.prosthesis.motor_position_m[i], made.prosthesis.motor_position_m[i],
                kPositionTolerance_m);
    ASSERT_NEAR(read.prosthesis.ankle_moment_nm[i], made.prosthesis.ankle_moment_nm[i],
                kMomentTolerance_nm);
    ASSERT_NEAR(read.prosthesis.tibia_gyro_rad_per_s[i], made.prosthesis.tibia_gyro_rad_per_s[i],
                kGyroTolerance_rad_per_s);
  }
  ASSERT_EQ(read.markers.size(), made.markers.size());
  ASSERT_EQ(read.markers.markers.size(), made.markers.markers.size());
  for (size_t k = 0; k < made.markers.markers.size(); ++k) {
    EXPECT_EQ(read.markers.markers[k].name, made.markers.markers[k].name);
    for (size_t i = 0; i < made.markers.size(); ++i) {
      const Vec3& a = read.markers.markers[k].position_m[i];
      const Vec3& b = made.markers.markers[k].position_m[i];
      ASSERT_NEAR(a.x, b.x, kPositionTolerance_m);
      ASSERT_NEAR(a.y, b.y, kPositionTolerance_m);
      ASSERT_NEAR(a.z, b.z, kPositionTolerance_m);
    }
  }
  ASSERT_EQ(read.cop.size(), made.cop.size());
  for (size_t i = 0; i < made.cop.size(); ++i) {
    ASSERT_NEAR(read.cop.time_s[i], made.cop.time_s[i], kTimeTolerance_s);
    ExpectNearOrBothNaN(read.cop.left.cop_ap_m[i], made.cop.left.cop_ap_m[i],
                        kPositionTolerance_m, "left ap", i);
    ExpectNearOrBothNaN(read.cop.right.cop_ml_m[i], made.cop.right.cop_ml_m[i],
                        kPositionTolerance_m, "right ml", i);
    ASSERT_NEAR(read.cop.left.force_vt_n[i], made.cop.left.force_vt_n[i], kForceTolerance_n);
  }
  ASSERT_EQ(read.recorded_events.size(), made.recorded_events.size());
  for (size_t i = 0; i < made.recorded_events.size(); ++i) {
    EXPECT_NEAR(read.recorded_events[i].time_s, made.recorded_events[i].time_s,
                kTimeTolerance_s);
    EXPECT_EQ(read.recorded_events[i].side, made.recorded_events[i].side);
    EXPECT_EQ(read.recorded_events[i].kind, made.recorded_events[i].kind);
  }
  EXPECT_TRUE(read.marker_gaps.filled.empty());
  EXPECT_TRUE(read.marker_gaps.left.empty());
}

TEST(SessionIoTest, FilesUseTheDocumentedColumnsAndUnits) {
  ScratchDir tmp;
  Session s = MakeExampleSession(NoGaps());
  s.prosthesis.ankle_angle_rad[0] = units::kPi / 2.0;        // 90 deg
  s.prosthesis.motor_position_m[0] = 0.0125;                  // 12.5 mm
  s.prosthesis.tibia_gyro_rad_per_s[0] = -units::kPi;         // -180 deg/s
  s.markers.markers[0].position_m[0] = Vec3{0.1, -0.2, 1.0};  // mm: 100 -200 1000
  WriteSession(tmp.path() / "s", s);
  EXPECT_EQ(Line(tmp.path() / "s/prosthesis.csv", 1),
            "time_s,ankle_angle_deg,motor_position_mm,ankle_moment_nm,tibia_gyro_deg_per_s");
  EXPECT_EQ(Line(tmp.path() / "s/prosthesis.csv", 2).substr(0, 24), "0.000000,90.0000,12.500,");
  EXPECT_NE(Line(tmp.path() / "s/prosthesis.csv", 2).find(",-180.000"), std::string::npos);
  EXPECT_EQ(Line(tmp.path() / "s/markers.csv", 1).substr(0, 37),
            "time_s,LASI_x_mm,LASI_y_mm,LASI_z_mm,");
  EXPECT_EQ(Line(tmp.path() / "s/markers.csv", 2).substr(0, 35),
            "0.000000,100.000,-200.000,1000.000,");
  EXPECT_EQ(Line(tmp.path() / "s/cop.csv", 1),
            "time_s,left_cop_ml_mm,left_cop_ap_mm,left_force_vt_n,right_cop_ml_mm,"
            "right_cop_ap_mm,right_force_vt_n");
  EXPECT_EQ(Line(tmp.path() / "s/events.csv", 1), "time_s,side,kind");
}

TEST(SessionIoTest, GapsAreFilledOrReportedOnRead) {
  ScratchDir tmp;
  WriteSession(tmp.path() / "s", MakeExampleSession());
  const Session s = ReadSession(tmp.path() / "s");
  ASSERT_EQ(s.marker_gaps.filled.size(), 1u);
  ASSERT_EQ(s.marker_gaps.left.size(), 1u);
  EXPECT_NEAR(s.marker_gaps.left[0].start_time_s, kExampleLongGapStart / 100.0, kTimeTolerance_s);
  const MarkerTrajectory* lhee = s.markers.Find("LHEE");
  const MarkerTrajectory* rtoe = s.markers.Find("RTOE");
  ASSERT_TRUE(lhee && rtoe);
  EXPECT_FALSE(std::isnan(lhee->position_m[kExampleShortGapStart + 2].y));
  EXPECT_TRUE(std::isnan(rtoe->position_m[kExampleLongGapStart + 10].y));

  SessionReadOptions no_fill;
  no_fill.max_gap_frames = 0;
  const Session raw = ReadSession(tmp.path() / "s", no_fill);
  EXPECT_EQ(raw.marker_gaps.left.size(), 2u);
  EXPECT_TRUE(raw.marker_gaps.filled.empty());
}

TEST(SessionIoTest, WriteReplacesAnExistingDirectoryWhole) {
  ScratchDir tmp;
  const fs::path dir = tmp.path() / "s";
  WriteSession(dir, MakeExampleSession());
  WriteText(dir / "stale.txt", "old");
  Session s = MakeExampleSession();
  s.recorded_events.clear();
  WriteSession(dir, s);
  EXPECT_FALSE(fs::exists(dir / "stale.txt"));
  EXPECT_FALSE(fs::exists(dir / "events.csv"));
  // A session that cannot be written leaves the old directory untouched.
  Session bad = MakeExampleSession();
  bad.markers.markers[0].position_m.pop_back();
  EXPECT_THROW(WriteSession(dir, bad), std::invalid_argument);
  EXPECT_TRUE(fs::exists(dir / "markers.csv"));
  for (const auto& e : fs::directory_iterator(tmp.path())) {
    EXPECT_EQ(e.path().filename(), "s") << "left behind: " << e.path();
  }
}

// One defect at a time in a valid session written to a scratch directory.
class SessionValidationTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = tmp_.path() / "s";
    WriteSession(dir_, MakeExampleSession());
    ASSERT_NO_THROW(ReadSession(dir_));
  }
  fs::path File(const char* name) const { return dir_ / name; }
  ScratchDir tmp_;
  fs::path dir_;
};

TEST_F(SessionValidationTest, MissingDirectory) {
  EXPECT_INPUT_ERROR(ReadSession(dir_ / "nope"), "nope: no such session directory");
}

TEST_F(SessionValidationTest, MissingFile) {
  fs::remove(File("markers.csv"));
  EXPECT_INPUT_ERROR(ReadSession(dir_), "markers.csv: missing file");
  fs::remove(File("session.toml"));
  EXPECT_INPUT_ERROR(ReadSession(dir_), "session.toml: missing file");
}

TEST_F(SessionValidationTest, MissingProsthesisFileForAProstheticController) {
  fs::remove(File("prosthesis.csv"));
  EXPECT_INPUT_ERROR(ReadSession(dir_), "prosthesis.csv: missing file", "kind is \"tibia\"");
  ReplaceInFile(File("session.toml"), "kind = 'tibia'", "kind = 'none'");
  EXPECT_NO_THROW(ReadSession(dir_));
}

TEST_F(SessionValidationTest, MissingColumn) {
  ReplaceInFile(File("cop.csv"), "left_force_vt_n,", "left_force,");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "cop.csv: missing column 'left_force_vt_n'",
                     "have: time_s, left_cop_ml_mm");
}

TEST_F(SessionValidationTest, NonNumericCell) {
  const std::string line3 = Line(File("prosthesis.csv"), 3);
  const std::string bad = line3.substr(0, line3.find(',')) + ",abc" +
                          line3.substr(line3.find(',', line3.find(',') + 1));
  ReplaceInFile(File("prosthesis.csv"), line3, bad);
  EXPECT_INPUT_ERROR(ReadSession(dir_),
                     "prosthesis.csv:3: column 'ankle_angle_deg': 'abc' is not a number");
}

TEST_F(SessionValidationTest, EmptyCellWhereTheDeviceLogsEverySample) {
  const std::string line4 = Line(File("prosthesis.csv"), 4);
  const size_t last = line4.rfind(',');
  ReplaceInFile(File("prosthesis.csv"), line4, line4.substr(0, last + 1));
  EXPECT_INPUT_ERROR(ReadSession(dir_), "prosthesis.csv:4: column 'tibia_gyro_deg_per_s'",
                     "empty cell");
}

// A biological ankle (controller "none", e.g. an imported lab trial) logs
// angle and moment but no motor position or gyro: those cells may be empty
// and read as NaN; angle and moment may not.
TEST_F(SessionValidationTest, EmptyMotorAndGyroCellsAllowedWithoutAProsthesis) {
  const std::string line4 = Line(File("prosthesis.csv"), 4);
  std::vector<std::string> cells;
  size_t start = 0;
  for (size_t comma; (comma = line4.find(',', start)) != std::string::npos; start = comma + 1) {
    cells.push_back(line4.substr(start, comma - start));
  }
  cells.push_back(line4.substr(start));
  ASSERT_EQ(cells.size(), 5u);
  const std::string no_device = cells[0] + "," + cells[1] + ",," + cells[3] + ",";
  ReplaceInFile(File("prosthesis.csv"), line4, no_device);
  EXPECT_INPUT_ERROR(ReadSession(dir_), "prosthesis.csv:4:", "empty cell");
  ReplaceInFile(File("session.toml"), "kind = 'tibia'", "kind = 'none'");
  const Session s = ReadSession(dir_);
  EXPECT_TRUE(std::isnan(s.prosthesis.motor_position_m[2]));
  EXPECT_TRUE(std::isnan(s.prosthesis.tibia_gyro_rad_per_s[2]));
  EXPECT_FALSE(std::isnan(s.prosthesis.ankle_angle_rad[2]));
  const std::string no_angle = cells[0] + ",,," + cells[3] + ",";
  ReplaceInFile(File("prosthesis.csv"), no_device, no_angle);
  EXPECT_INPUT_ERROR(ReadSession(dir_), "prosthesis.csv:4: column 'ankle_angle_deg'");
}

TEST_F(SessionValidationTest, NonIncreasingTimeStamps) {
  // Line 12 holds t = 0.10 s; make it 0.05 s (before line 11's 0.09 s).
  ReplaceInFile(File("markers.csv"), "\n0.100000,", "\n0.050000,");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "markers.csv:12: column 'time_s': time stamp 0.05",
                     "after 0.09 (line 11)", "expected increasing");
}

TEST_F(SessionValidationTest, DuplicatedTimeStamps) {
  ReplaceInFile(File("prosthesis.csv"), "\n0.100000,", "\n0.090000,");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "prosthesis.csv:12: column 'time_s'",
                     "duplicated time stamp 0.09 (same as line 11)");
}

TEST_F(SessionValidationTest, RateDisagreesWithSessionToml) {
  ReplaceInFile(File("session.toml"), "cop_hz = 65.0", "cop_hz = 100.0");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "cop.csv:2-", "column 'time_s': sampling rate 65.00 Hz",
                     "expected 100 Hz from session.toml [rates] cop_hz");
}

TEST_F(SessionValidationTest, WrongUnitInColumnName) {
  ReplaceInFile(File("prosthesis.csv"), "ankle_angle_deg", "ankle_angle_rad");
  EXPECT_INPUT_ERROR(ReadSession(dir_),
                     "prosthesis.csv:1: column 2 'ankle_angle_rad': unit 'rad', expected 'deg'");
}

TEST_F(SessionValidationTest, WrongUnitInMarkerColumn) {
  ReplaceInFile(File("markers.csv"), "LHEE_y_mm", "LHEE_y_m");
  EXPECT_INPUT_ERROR(ReadSession(dir_),
                     "markers.csv:1: column 15 'LHEE_y_m': unit 'm', expected 'mm'");
  ReplaceInFile(File("markers.csv"), "LHEE_y_m", "LHEE_w_mm");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "markers.csv:1: column 15 'LHEE_w_mm': expected");
}

TEST_F(SessionValidationTest, IncompleteMarkerTriplet) {
  ReplaceInFile(File("markers.csv"), "LHEE_z_mm", "LHEX_z_mm");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "missing column 'LHEE_z_mm'");
}

TEST_F(SessionValidationTest, TooFewSamples) {
  WriteText(File("prosthesis.csv"),
            "time_s,ankle_angle_deg,motor_position_mm,ankle_moment_nm,tibia_gyro_deg_per_s\n"
            "0.00,1,2,3,4\n0.01,1,2,3,4\n0.02,1,2,3,4\n");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "prosthesis.csv: 3 samples, expected at least 10");
}

TEST_F(SessionValidationTest, MarkerRoleWithoutItsMarker) {
  ReplaceInFile(File("session.toml"), "'RHEE' = 'RHEE'", "'RHEE' = 'RHEEL'");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "markers.csv: missing columns 'RHEEL_x_mm'",
                     "marker role RHEE");
}

TEST_F(SessionValidationTest, BadEventValue) {
  ReplaceInFile(File("events.csv"), "left,foot_strike", "left,heel_strike");
  EXPECT_INPUT_ERROR(ReadSession(dir_), "events.csv:2: column 'kind': 'heel_strike'",
                     "expected 'foot_strike' or 'toe_off'");
}

TEST_F(SessionValidationTest, HeaderOnlyCopMeansNoForceData) {
  WriteText(File("cop.csv"),
            "time_s,left_cop_ml_mm,left_cop_ap_mm,left_force_vt_n,right_cop_ml_mm,"
            "right_cop_ap_mm,right_force_vt_n\n");
  const Session s = ReadSession(dir_);
  EXPECT_EQ(s.cop.size(), 0u);
}

TEST_F(SessionValidationTest, InvalidOptions) {
  SessionReadOptions o;
  o.rate_tolerance = 0.0;
  EXPECT_INPUT_ERROR(ReadSession(dir_, o), "rate_tolerance");
}

}  // namespace
}  // namespace ankletune::datasets
