// Tests of datasets/import: a synthetic overground C3D walk written byte by
// byte (walking along lab -x, so the axes must be detected as ml=+y ap=-x
// vt=+z; two single-foot plate contacts and one contact touched by both
// feet), a two-belt treadmill whose belts are shared by the feet, a CSV table with mm/deg columns and the opposite sign convention,
// and the three real recordings (import, write, read back).
#include "datasets/import.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "datasets/atomic_file.h"
#include "datasets/force_plate.h"
#include "datasets/input_error.h"
#include "datasets/session_io.h"
#include "datasets/units.h"
#include "tests/datasets/c3d_test_writer.h"
#include "tests/realdata.h"

namespace ankletune::datasets {
namespace {

using testing::C3dProc;
using testing::C3dSpec;
using testing::Chars;
using testing::Num;

constexpr double kPositionTolerance_m = 1e-4;   // float32 mm
constexpr double kForceTolerance_n = 1e-2;
constexpr double kSpeedTolerance = 1e-6;

constexpr int kFrames = 200;
constexpr double kRate = 100.0;
constexpr double kSpeed = 1.2;  // m/s along lab -x

struct P {
  double x, y, z;
};
P Cross(P a, P b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// Plate centred at lab (cx, cy) mm, 400 x 600 mm, AMTI axes (x = -X, y = +Y,
// z = -Z), transducer 40 mm below the surface.
std::vector<double> PlateCorners(double cx, double cy) {
  const double hx = 200, hy = 300;
  return {cx - hx, cy + hy, 0, cx + hx, cy + hy, 0, cx + hx, cy - hy, 0, cx - hx, cy - hy, 0};
}
// Channels (plate frame) of a vertical load `fz_up` N at lab point (x, y) mm.
std::vector<double> PlateChannels(double cx, double cy, double x_mm, double y_mm, double fz_up) {
  if (fz_up <= 0) return {0, 0, 0, 0, 0, 0};
  const P f{0, 0, -fz_up};                       // reaction, plate z down
  const P r{-(x_mm - cx), y_mm - cy, -40.0};     // from O (40 mm below centre)
  const P m = Cross(r, f);
  return {f.x, f.y, f.z, m.x, m.y, m.z};
}

struct Walk {
  std::string bytes;
  // Expected CoP (lab mm) of each plate per frame, NaN when unloaded.
};

// Eight markers (LASI ... RTOE) at kRate and type-2 plates centred at
// `centres` (lab mm, PlateCorners), analog channels 6 per plate in order;
// `groups` beyond POINT, ANALOG, FORCE_PLATFORM are the caller's.
C3dSpec PlatesSpec(const std::vector<std::array<double, 2>>& centres) {
  const int plates = static_cast<int>(centres.size());
  C3dSpec s;
  s.proc = C3dProc::kIntel;
  s.float_storage = true;
  s.point_scale = 0.1f;
  s.rate_hz = static_cast<float>(kRate);
  s.first_frame = 1;
  s.points = 8;
  s.analog_channels = 6 * plates;
  s.analog_per_frame = 1;
  s.groups = {{1, "POINT", ""}, {2, "ANALOG", ""}, {3, "FORCE_PLATFORM", ""}};
  s.params.push_back(Num(1, "USED", 2, {}, {8}));
  s.params.push_back(Num(1, "SCALE", 4, {}, {-0.1}));
  s.params.push_back(Num(1, "RATE", 4, {}, {kRate}));
  s.params.push_back(Chars(1, "LABELS", 4, {"LASI", "RASI", "LPSI", "RPSI", "LHEE", "RHEE", "LTOE", "RTOE"}));
  s.params.push_back(Num(2, "USED", 2, {}, {6.0 * plates}));
  std::vector<std::string> units;
  for (int p = 0; p < plates; ++p) units.insert(units.end(), {"N", "N", "N", "Nmm", "Nmm", "Nmm"});
  s.params.push_back(Chars(2, "UNITS", 3, units));
  s.params.push_back(Num(3, "USED", 2, {}, {1.0 * plates}));
  s.params.push_back(Num(3, "TYPE", 2, {plates}, std::vector<double>(plates, 2.0)));
  std::vector<double> corners, origin;
  for (const auto& c : centres) {
    const auto k = PlateCorners(c[0], c[1]);
    corners.insert(corners.end(), k.begin(), k.end());
    origin.insert(origin.end(), {0, 0, 40});
  }
  s.params.push_back(Num(3, "CORNERS", 4, {3, 4, plates}, corners));
  s.params.push_back(Num(3, "ORIGIN", 4, {3, plates}, origin));
  std::vector<double> ch;
  for (int c = 1; c <= 6 * plates; ++c) ch.push_back(c);
  s.params.push_back(Num(3, "CHANNEL", 2, {6, plates}, ch));
  return s;
}

// Left foot flat at lab x = -1000 mm (heel) during frames 50-109 on plate 1;
// right foot at x = -1700 mm during frames 100-159 on plate 2; frames
// 170-189 both feet stand on plate 3, the CoP under the left foot first,
// then under the right foot.
std::string BuildWalk() {
  C3dSpec s = PlatesSpec({{-1100, -100}, {-1800, 100}, {-2600, 0}});
  s.groups.push_back({4, "EVENT", ""});
  s.params.push_back(Num(4, "USED", 2, {}, {2}));
  s.params.push_back(Chars(4, "CONTEXTS", 5, {"Left", "Right"}));
  s.params.push_back(Chars(4, "LABELS", 11, {"Foot Strike", "Foot Strike"}));
  s.params.push_back(Num(4, "TIMES", 4, {2, 2}, {0, 49 / kRate, 0, 99 / kRate}));
  for (int f = 0; f < kFrames; ++f) {
    const double px = -1000.0 * kSpeed * f / kRate;  // pelvis x, mm
    auto foot = [&](bool left, bool stance, double heel_x, double y) {
      // heel and toe (toe 200 mm ahead along -x); in swing, 150 mm up.
      const double z = stance ? 50.0 : 150.0;
      const double hx = stance ? heel_x : px + (left ? 100.0 : -100.0);
      (void)left;
      return std::vector<double>{hx, y, z, hx - 200.0, y, z - 30.0};
    };
    const bool both = f >= 170 && f < 190;
    const auto l = foot(true, (f >= 50 && f < 110) || both, both ? -2500.0 : -1000.0, -100.0);
    const auto r = foot(false, (f >= 100 && f < 160) || both, both ? -2500.0 : -1700.0, 100.0);
    std::vector<double> row = {px,       -120.0, 950.0, 0, px,       120.0, 950.0, 0,
                               px + 150, -60.0,  960.0, 0, px + 150, 60.0,  960.0, 0};
    row.insert(row.end(), {l[0], l[1], l[2], 0, r[0], r[1], r[2], 0, l[3], l[4], l[5], 0, r[3], r[4], r[5], 0});
    // Plate loads: CoP moves heel -> toe over the contact.
    std::vector<double> a1 = PlateChannels(-1100, -100, -1000.0 - 2.0 * (f - 50), -100.0,
                                           f >= 50 && f < 110 ? 700.0 : 0.0);
    std::vector<double> a2 = PlateChannels(-1800, 100, -1700.0 - 2.0 * (f - 100), 100.0,
                                           f >= 100 && f < 160 ? 650.0 : 0.0);
    std::vector<double> a3 = PlateChannels(-2600, 0, -2550.0, f < 180 ? -100.0 : 100.0, both ? 600.0 : 0.0);
    row.insert(row.end(), a1.begin(), a1.end());
    row.insert(row.end(), a2.begin(), a2.end());
    row.insert(row.end(), a3.begin(), a3.end());
    s.frames.push_back(row);
  }
  return s.Build();
}

TEST(ImportC3d, DetectsAxesAssignsContactsAndSplitsBothFeet) {
  const c3d::File file = c3d::ParseC3d(BuildWalk(), "walk.c3d");
  ImportMap map;  // everything detected
  ImportReport report;
  const Session s = ImportC3d(file, map, &report);
  EXPECT_TRUE(report.axes_detected);
  EXPECT_EQ(report.axes, "ml=+y ap=-x vt=+z");
  ASSERT_EQ(s.markers.size(), static_cast<size_t>(kFrames));
  EXPECT_EQ(s.markers.markers.size(), 8u);
  // Session coordinates: ML = lab y, AP = -lab x.
  const MarkerTrajectory* lasi = s.MarkerForRole("LASI");
  ASSERT_NE(lasi, nullptr);
  EXPECT_NEAR(lasi->position_m[10].x, -0.120, kPositionTolerance_m);
  EXPECT_NEAR(lasi->position_m[10].y, kSpeed * 10 / kRate, kPositionTolerance_m);
  EXPECT_NEAR(lasi->position_m[10].z, 0.950, kPositionTolerance_m);
  EXPECT_NEAR(s.meta.speed_m_per_s, kSpeed, kSpeedTolerance);

  ASSERT_EQ(report.contacts.size(), 3u);
  EXPECT_EQ(report.contacts[0].foot, "left");
  EXPECT_EQ(report.contacts[1].foot, "right");
  EXPECT_EQ(report.contacts[2].foot, "split");
  EXPECT_EQ(report.contacts[2].frames_left, 10u);
  EXPECT_EQ(report.contacts[2].frames_right, 10u);
  EXPECT_EQ(report.contacts_left_out, 0u);
  ASSERT_EQ(s.cop.size(), static_cast<size_t>(kFrames));
  // Left stance on plate 1: CoP from the heel (AP 1.0 m) forward 2 mm/frame.
  EXPECT_NEAR(s.cop.left.force_vt_n[60], 700.0, kForceTolerance_n);
  EXPECT_NEAR(s.cop.left.cop_ml_m[60], -0.100, kPositionTolerance_m);
  EXPECT_NEAR(s.cop.left.cop_ap_m[60], 1.000 + 0.002 * 10, kPositionTolerance_m);
  EXPECT_NEAR(s.cop.right.force_vt_n[120], 650.0, kForceTolerance_n);
  EXPECT_NEAR(s.cop.right.cop_ml_m[120], 0.100, kPositionTolerance_m);
  EXPECT_NEAR(s.cop.right.cop_ap_m[120], 1.700 + 0.002 * 20, kPositionTolerance_m);
  // Overground: swing just before a contact is known unloaded, elsewhere the
  // load of a foot off the plates is unknown.
  EXPECT_DOUBLE_EQ(s.cop.left.force_vt_n[47], 0.0);
  EXPECT_TRUE(std::isnan(s.cop.left.force_vt_n[20]));
  EXPECT_TRUE(std::isnan(s.cop.left.cop_ml_m[20]));
  // The plate both feet stand on: the CoP under the left foot (ML -0.1 m)
  // first is the left foot's, then under the right foot (ML +0.1 m) the
  // right's; AP 2.55 m, between heel and toe.
  EXPECT_NEAR(s.cop.left.force_vt_n[175], 600.0, kForceTolerance_n);
  EXPECT_NEAR(s.cop.left.cop_ml_m[175], -0.100, kPositionTolerance_m);
  EXPECT_NEAR(s.cop.left.cop_ap_m[175], 2.550, kPositionTolerance_m);
  EXPECT_NEAR(s.cop.right.force_vt_n[185], 600.0, kForceTolerance_n);
  EXPECT_NEAR(s.cop.right.cop_ml_m[185], 0.100, kPositionTolerance_m);
  EXPECT_TRUE(std::isnan(s.cop.right.force_vt_n[175]));  // overground, not its frame: unknown
  bool reported = false;
  for (const auto& n : report.notes) reported |= n.find("touched by both feet, split") != std::string::npos;
  EXPECT_TRUE(reported);

  ASSERT_EQ(s.recorded_events.size(), 2u);
  EXPECT_EQ(s.recorded_events[0].side, Side::kLeft);
  EXPECT_EQ(s.recorded_events[0].kind, EventKind::kFootStrike);
  EXPECT_NEAR(s.recorded_events[0].time_s, 0.49, 1e-6);
  EXPECT_EQ(s.recorded_events[1].side, Side::kRight);
  EXPECT_EQ(s.meta.source, "imported");
  EXPECT_EQ(s.meta.controller.kind, ControllerKind::kNone);
}

// A split-belt treadmill (plate 1 the left belt, centred at lab x = -200 mm,
// plate 2 the right belt at x = +200 mm; the subject walks towards +y):
//  frames 10-39: the left foot alone (heel (-20, -100), toe (-20, +100) mm)
//    stands on both belts: 420 N at (-40, 20) on plate 1, 280 N at (10, -30)
//    on plate 2; the right foot swings far ahead.
//  frames 40-49: double support on the right belt: plate 1 keeps 300 N of
//    the left foot at (-40, 20); plate 2 carries 100 N of the left foot at
//    (10, -30) and 300 N of the right foot (heel (200, -100), toe
//    (200, +100)) at (200, 0), a CoP under neither foot.
//  frames 50-79: the right foot alone on plate 2, 700 N at (200, -20).
// Closed form: left 700 N at ((420 * -40 + 280 * 10) / 700, (420 * 20 +
// 280 * -30) / 700) = (-20, 0) mm over 10-39; right 700 N at (200, -20) mm
// over 50-79; 40-49 cannot be split (both feet on plate 2) and is dropped.
// Plate 2's one contact is touched by both feet, so before the split the
// whole contact was left out for both feet.
std::string BuildTwoBeltTreadmill() {
  C3dSpec s = PlatesSpec({{-200, 0}, {200, 0}});
  for (int f = 0; f < 100; ++f) {
    const bool left_down = f >= 10 && f < 50, right_down = f >= 40 && f < 80;
    // A foot in swing: 150 mm up, 500 mm ahead, off the belts' CoPs.
    auto foot = [](bool down, double x) {
      return down ? std::vector<double>{x, -100, 50, x, 100, 30} : std::vector<double>{x, 400, 150, x, 600, 130};
    };
    const auto l = foot(left_down, -20), r = foot(right_down, 200);
    std::vector<double> row = {-120, 50, 950, 0, 120, 50, 950, 0, -60, -100, 960, 0, 60, -100, 960, 0};
    row.insert(row.end(), {l[0], l[1], l[2], 0, r[0], r[1], r[2], 0, l[3], l[4], l[5], 0, r[3], r[4], r[5], 0});
    std::vector<double> a1(6, 0.0), a2(6, 0.0);
    if (f >= 10 && f < 40) {
      a1 = PlateChannels(-200, 0, -40, 20, 420);
      a2 = PlateChannels(200, 0, 10, -30, 280);
    } else if (f >= 40 && f < 50) {
      a1 = PlateChannels(-200, 0, -40, 20, 300);
      // plate 2: the two feet's loads summed (force and moment are linear).
      const auto a = PlateChannels(200, 0, 10, -30, 100), b = PlateChannels(200, 0, 200, 0, 300);
      for (size_t c = 0; c < 6; ++c) a2[c] = a[c] + b[c];
    } else if (f >= 50 && f < 80) {
      a2 = PlateChannels(200, 0, 200, -20, 700);
    }
    row.insert(row.end(), a1.begin(), a1.end());
    row.insert(row.end(), a2.begin(), a2.end());
    s.frames.push_back(row);
  }
  return s.Build();
}

TEST(ImportC3d, TwoBeltTreadmillSplitsTheCopByFoot) {
  const c3d::File file = c3d::ParseC3d(BuildTwoBeltTreadmill(), "belts.c3d");
  const ImportMap map = ParseImportMap(
      "speed_m_per_s = 1.0\n[axes]\nml = \"+x\"\nap = \"+y\"\nvt = \"+z\"\n", "m.toml");
  ImportReport report;
  const Session s = ImportC3d(file, map, &report);
  ASSERT_EQ(report.contacts.size(), 2u);
  EXPECT_EQ(report.contacts[0].foot, "left");
  EXPECT_EQ(report.contacts[1].foot, "split");
  EXPECT_EQ(report.contacts[1].frames_left, 30u);
  EXPECT_EQ(report.contacts[1].frames_right, 30u);
  EXPECT_EQ(report.contacts[1].frames_dropped, 10u);
  EXPECT_EQ(report.contacts_left_out, 0u);
  for (size_t i = 10; i < 40; ++i) {
    EXPECT_NEAR(s.cop.left.force_vt_n[i], 700.0, kForceTolerance_n) << i;
    EXPECT_NEAR(s.cop.left.cop_ml_m[i], -0.020, kPositionTolerance_m) << i;
    EXPECT_NEAR(s.cop.left.cop_ap_m[i], 0.000, kPositionTolerance_m) << i;
    EXPECT_DOUBLE_EQ(s.cop.right.force_vt_n[i], 0.0) << i;  // treadmill: off the belts, unloaded
  }
  for (size_t i = 40; i < 50; ++i) {
    EXPECT_TRUE(std::isnan(s.cop.left.force_vt_n[i])) << i;
    EXPECT_TRUE(std::isnan(s.cop.right.force_vt_n[i])) << i;
    EXPECT_TRUE(std::isnan(s.cop.right.cop_ap_m[i])) << i;
  }
  for (size_t i = 50; i < 80; ++i) {
    EXPECT_NEAR(s.cop.right.force_vt_n[i], 700.0, kForceTolerance_n) << i;
    EXPECT_NEAR(s.cop.right.cop_ml_m[i], 0.200, kPositionTolerance_m) << i;
    EXPECT_NEAR(s.cop.right.cop_ap_m[i], -0.020, kPositionTolerance_m) << i;
    EXPECT_DOUBLE_EQ(s.cop.left.force_vt_n[i], 0.0) << i;
  }
  // What was dropped, when and why, in the import's notes.
  bool said = false;
  for (const auto& n : report.notes) {
    said |= n.find("plate 2 contact 0.10-0.79 s") != std::string::npos &&
            n.find("10 frames dropped for both feet (0.40-0.49 s") != std::string::npos &&
            n.find("both feet load the plate") != std::string::npos;
  }
  EXPECT_TRUE(said) << report.Summary();
}

TEST(ImportC3d, MapAxesAndFixedPlateFeetOverrideDetection) {
  const c3d::File file = c3d::ParseC3d(BuildWalk(), "walk.c3d");
  ImportMap map = ParseImportMap(
      "speed_m_per_s = 0.9\n[axes]\nml = \"+y\"\nap = \"-x\"\nvt = \"+z\"\n"
      "[plates]\nfeet = [\"right\", \"auto\", \"none\"]\n",
      "m.toml");
  ImportReport report;
  const Session s = ImportC3d(file, map, &report);
  EXPECT_FALSE(report.axes_detected);
  EXPECT_EQ(report.contacts[0].foot, "right");
  EXPECT_EQ(report.contacts[2].foot, "none");
  EXPECT_NEAR(s.cop.right.force_vt_n[60], 700.0, kForceTolerance_n);
  EXPECT_DOUBLE_EQ(s.meta.speed_m_per_s, 0.9);
  EXPECT_EQ(report.speed_source, "map");
}

TEST(ImportC3d, MappedMarkerMissingIsAnError) {
  const c3d::File file = c3d::ParseC3d(BuildWalk(), "walk.c3d");
  const ImportMap map = ParseImportMap("[markers]\nLASI = \"LASIS\"\n", "m.toml");
  try {
    ImportC3d(file, map);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("'LASIS'"), std::string::npos) << w;
    EXPECT_NE(w.find("markers.LASI"), std::string::npos) << w;
  }
}

TEST(ImportCsv, UnitsSignsAxesAndEventsFile) {
  const auto dir = std::filesystem::path(ANKLETUNE_BINARY_DIR) / "import_csv_test";
  std::filesystem::create_directories(dir);
  // 100 Hz, lab: x forward, y up, z right; positions mm, angle deg
  // plantarflexion-positive, moment N·mm dorsiflexion-positive.
  std::string csv = "t,hx,hy,hz,cx,cy,cz,fx,fy,fz,ang,mom,belt\n";
  for (int i = 0; i < 50; ++i) {
    const double load = i < 25 ? 600.0 : 5.0;
    csv += std::to_string(i * 0.01) + "," + std::to_string(100.0 - 8.0 * i) + ",40,-90," +
           std::to_string(120.0 - 8.0 * i) + ",0,-95,10," + std::to_string(load) + ",3," +
           std::to_string(-5.0 + i) + "," + std::to_string(-1000.0 * i) + ",0.8\n";
  }
  WriteFileAtomic(dir / "trial.csv", csv);
  WriteFileAtomic(dir / "trial_events.csv", "lhs,lto\n0.02,0.24\n0.5,\n");
  const ImportMap map = ParseImportMap(R"(
format = "csv"
[axes]
ml = "+z"
ap = "+x"
vt = "+y"
[csv]
time_column = "t"
speed_columns = ["belt"]
[markers.LHEE]
name = "LeftFoot"
x = "hx"
y = "hy"
z = "hz"
unit = "mm"
[cop.left]
x = "cx"
y = "cy"
z = "cz"
unit = "mm"
force_x = "fx"
force_y = "fy"
force_z = "fz"
[prosthesis.left]
ankle_angle = { column = "ang", unit = "deg", sign = "plantarflexion_positive" }
ankle_moment = { column = "mom", unit = "Nmm", sign = "dorsiflexion_positive" }
[events]
source = "csv"
file = "trial_events.csv"
left_foot_strike = "lhs"
left_toe_off = "lto"
)",
                                       "csv_map.toml");
  ImportReport report;
  const Session s = ImportRecording(dir / "trial.csv", map, &report);
  ASSERT_EQ(s.markers.size(), 50u);
  EXPECT_NEAR(s.meta.marker_rate_hz, 100.0, 1e-6);
  const MarkerTrajectory* heel = s.MarkerForRole("LHEE");
  ASSERT_NE(heel, nullptr);
  EXPECT_EQ(heel->name, "LeftFoot");
  EXPECT_NEAR(heel->position_m[10].x, -0.090, 1e-12);  // ML = lab z
  EXPECT_NEAR(heel->position_m[10].y, 0.100 - 0.080, 1e-12);  // AP = lab x
  EXPECT_NEAR(heel->position_m[10].z, 0.040, 1e-12);  // VT = lab y
  EXPECT_NEAR(s.cop.left.force_vt_n[3], 600.0, 1e-12);
  EXPECT_NEAR(s.cop.left.cop_ml_m[3], -0.095, 1e-12);
  EXPECT_NEAR(s.cop.left.cop_ap_m[3], 0.120 - 0.024, 1e-12);
  EXPECT_TRUE(std::isnan(s.cop.left.cop_ap_m[30]));   // 5 N: unloaded
  EXPECT_TRUE(std::isnan(s.cop.right.force_vt_n[3]));  // no right columns
  ASSERT_EQ(s.prosthesis.size(), 50u);
  // raw +5 deg plantarflexion at i = 10 -> -5 deg dorsiflexion-positive.
  EXPECT_NEAR(s.prosthesis.ankle_angle_rad[10], -units::DegToRad(5.0), 1e-12);
  // raw -10000 N·mm dorsiflexion-positive -> +10 N·m plantarflexion.
  EXPECT_NEAR(s.prosthesis.ankle_moment_nm[10], 10.0, 1e-12);
  ASSERT_EQ(s.recorded_events.size(), 3u);
  EXPECT_NEAR(s.recorded_events[0].time_s, 0.02, 1e-12);
  EXPECT_EQ(s.recorded_events[1].kind, EventKind::kToeOff);
  EXPECT_NEAR(s.meta.speed_m_per_s, 0.8, 1e-12);

  // CoP samples not under the foot are dropped when the map asks: the CoP
  // is hypot(0.02, 0.005) = 0.0206 m from the heel here.
  ImportMap near = map;
  near.max_cop_to_foot_m = 0.03;
  EXPECT_NEAR(ImportRecording(dir / "trial.csv", near).cop.left.cop_ap_m[3], 0.096, 1e-12);
  near.max_cop_to_foot_m = 0.02;
  ImportReport near_report;
  EXPECT_TRUE(std::isnan(ImportRecording(dir / "trial.csv", near, &near_report).cop.left.cop_ap_m[3]));
  bool noted = false;
  for (const auto& n : near_report.notes) noted |= n.find("left CoP: 25 of 25 loaded samples") == 0;
  EXPECT_TRUE(noted);

  // A column the map names but the table lacks.
  ImportMap bad = map;
  bad.csv_markers["LHEE"].lab_xyz[1] = "hy_missing";
  try {
    ImportRecording(dir / "trial.csv", bad);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("hy_missing"), std::string::npos) << e.what();
  }
}

// --- real recordings -----------------------------------------------------------

std::filesystem::path Real(const char* name) {
  return std::filesystem::path(ANKLETUNE_REALDATA_DIR) / name;
}
std::filesystem::path Map(const char* name) {
  return std::filesystem::path(ANKLETUNE_SOURCE_DIR) / "datasets/example/maps" / name;
}

TEST(ImportRealData, PlugInGaitOvergroundRoundTrip) {
  const auto path = Real("PiG_Motion3_FF.c3d");
  ANKLETUNE_REQUIRE_REALDATA(path);
  ImportReport report;
  const Session s = ImportRecording(path, ReadImportMap(Map("pig_overground.toml")), &report);
  EXPECT_EQ(report.axes, "ml=+x ap=+y vt=+z");
  EXPECT_EQ(report.missing_roles.size(), 0u);
  EXPECT_EQ(report.contacts_left_out, 0u);
  ASSERT_EQ(report.contacts.size(), 3u);
  // Plates 1-3 in walking order: left, right, left.
  EXPECT_EQ(report.contacts[0].foot, "left");
  EXPECT_EQ(report.contacts[1].foot, "right");
  EXPECT_EQ(report.contacts[2].foot, "left");
  EXPECT_EQ(s.recorded_events.size(), 12u);
  // Overground walking speed of an adult: 0.8-1.8 m/s.
  EXPECT_GT(s.meta.speed_m_per_s, 0.8);
  EXPECT_LT(s.meta.speed_m_per_s, 1.8);
  const auto dir = std::filesystem::path(ANKLETUNE_BINARY_DIR) / "import_real_pig";
  WriteSession(dir, s);
  const Session back = ReadSession(dir);
  EXPECT_EQ(back.markers.size(), s.markers.size());
  EXPECT_EQ(back.recorded_events.size(), s.recorded_events.size());
  EXPECT_EQ(back.meta.marker_map.at("LASI"), "LASI");
}

// Both feet sometimes on one belt (README of the recording): the 8 contacts
// they share are split by foot, none left out whole; only the frames where
// both feet load one belt (double support, ~0.1 s a step) are dropped.
TEST(ImportRealData, TreadmillSharedBeltContactsSplitByFoot) {
  const auto path = Real("gaitalytics_treadmill_events.c3d");
  ANKLETUNE_REQUIRE_REALDATA(path);
  ImportReport report;
  const ImportMap map = ReadImportMap(Map("gaitalytics_treadmill.toml"));
  const Session s = ImportRecording(path, map, &report);
  // The subject walks towards lab -y on the belts.
  EXPECT_EQ(report.axes, "ml=-x ap=-y vt=+z");
  EXPECT_EQ(s.recorded_events.size(), 43u);
  EXPECT_EQ(report.contacts_left_out, 0u);
  size_t single = 0, split = 0;
  for (const auto& c : report.contacts) {
    single += c.foot == "left" || c.foot == "right";
    if (c.foot != "split") continue;
    ++split;
    EXPECT_EQ(c.frames_left + c.frames_right + c.frames_dropped, c.frames);
    EXPECT_GT(c.frames_left, 0u);
    EXPECT_GT(c.frames_right, 0u);
    EXPECT_LE(c.frames_dropped, 20u);  // one double support: 0.1-0.2 s
  }
  EXPECT_EQ(split, 8u);
  EXPECT_EQ(single + split, report.contacts.size());
  // Conservation, against the plates read independently of the import:
  // where neither foot is dropped, the feet carry what the belts carry.
  ForcePlateOptions po;
  po.min_vertical_force_n = map.min_vertical_force_n;
  const auto plates = ComputeForcePlates(c3d::ReadC3d(path), po);
  ASSERT_EQ(plates.size(), 2u);
  size_t checked = 0;
  for (size_t i = 0; i < s.cop.size(); ++i) {
    const double l = s.cop.left.force_vt_n[i], r = s.cop.right.force_vt_n[i];
    if (std::isnan(l) || std::isnan(r)) continue;
    double belts = 0.0;
    for (const auto& p : plates) {
      if (!std::isnan(p.cop_m[i].x)) belts += p.vertical_force_n[i];
    }
    EXPECT_NEAR(l + r, belts, 0.5) << s.cop.time_s[i];
    ++checked;
  }
  EXPECT_GT(checked, s.cop.size() * 9 / 10);
  // Left foot on the left belt: ML negative (left of the midline).
  const MarkerTrajectory* lhee = s.MarkerForRole("LHEE");
  ASSERT_NE(lhee, nullptr);
  EXPECT_LT(lhee->position_m[0].x, 0.0);
  const auto dir = std::filesystem::path(ANKLETUNE_BINARY_DIR) / "import_real_treadmill";
  WriteSession(dir, s);
  EXPECT_EQ(ReadSession(dir).markers.size(), s.markers.size());
}

TEST(ImportRealData, MooreTreadmillCsv) {
  const auto path = Real("moore2013_UnpertPre_data.csv");
  ANKLETUNE_REQUIRE_REALDATA(path);
  ImportReport report;
  const Session s = ImportRecording(path, ReadImportMap(Map("moore2013_treadmill.toml")), &report);
  EXPECT_EQ(s.markers.size(), 6001u);
  EXPECT_NEAR(s.meta.marker_rate_hz, 100.0, 1.0);
  EXPECT_GT(s.recorded_events.size(), 150u);
  // Left foot is left of the right foot: ML(left) < ML(right).
  EXPECT_LT(s.MarkerForRole("LHEE")->position_m[100].x, s.MarkerForRole("RHEE")->position_m[100].x);
  // Ankle range of motion in walking is 20-40 degrees.
  double lo = 1e9, hi = -1e9;
  for (double a : s.prosthesis.ankle_angle_rad) {
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  EXPECT_GT(units::RadToDeg(hi - lo), 20.0);
  EXPECT_LT(units::RadToDeg(hi - lo), 60.0);
}

}  // namespace
}  // namespace ankletune::datasets
