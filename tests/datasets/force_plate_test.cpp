// Tests of datasets/force_plate: known point loads on synthetic plates of
// types 2, 3 and 4 (the moments the test computes as r × F about the
// transducer origin, or the Kistler sensor loads whose weighted mean is the
// CoP), and the real recordings (CoP inside the plate outline while loaded).
#include "datasets/force_plate.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>

#include "datasets/input_error.h"
#include "tests/datasets/c3d_test_writer.h"
#include "tests/realdata.h"

namespace ankletune::datasets {
namespace {

using testing::C3dProc;
using testing::C3dSpec;
using testing::Chars;
using testing::Num;

constexpr double kCopTolerance_m = 1e-5;    // float32 channels
constexpr double kForceTolerance_n = 1e-3;

struct V {
  double x, y, z;
};
V Cross(V a, V b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// One plate, 600 (plate x) by 400 (plate y) mm, centred at lab (1000, 500, 0)
// mm, rotated like the real AMTI plates: plate x = -lab X, plate y = +lab Y,
// plate z = -lab Z (down).
std::vector<double> Corners() {
  const double cx = 1000, cy = 500, hx = 300, hy = 200;
  // corner 1 (+x +y plate) = lab (cx - hx, cy + hy), 2 (-x +y), 3 (-x -y), 4 (+x -y)
  return {cx - hx, cy + hy, 0, cx + hx, cy + hy, 0, cx + hx, cy - hy, 0, cx - hx, cy - hy, 0};
}

C3dSpec PlateSpec(int type, int channels, const std::vector<double>& origin_mm,
                  const std::vector<std::vector<double>>& analog_per_frame,
                  const std::vector<double>& cal = {}) {
  C3dSpec s;
  s.proc = C3dProc::kIntel;
  s.float_storage = true;
  s.point_scale = 0.1f;
  s.points = 1;
  s.analog_channels = channels;
  s.analog_per_frame = 2;
  s.groups = {{1, "POINT", ""}, {2, "ANALOG", ""}, {3, "FORCE_PLATFORM", ""}};
  s.params.push_back(Num(1, "USED", 2, {}, {1}));
  s.params.push_back(Num(1, "SCALE", 4, {}, {-0.1}));
  s.params.push_back(Num(1, "RATE", 4, {}, {100}));
  s.params.push_back(Chars(1, "LABELS", 4, {"M"}));
  s.params.push_back(Num(2, "USED", 2, {}, {static_cast<double>(channels)}));
  std::vector<std::string> units(static_cast<size_t>(channels), "N");
  if (type != 3) units[3] = units[4] = units[5] = "Nmm";
  s.params.push_back(Chars(2, "UNITS", 3, units));
  s.params.push_back(Num(3, "USED", 2, {}, {1}));
  s.params.push_back(Num(3, "TYPE", 2, {1}, {static_cast<double>(type)}));
  s.params.push_back(Num(3, "CORNERS", 4, {3, 4, 1}, Corners()));
  s.params.push_back(Num(3, "ORIGIN", 4, {3, 1}, origin_mm));
  std::vector<double> ch;
  for (int c = 1; c <= channels; ++c) ch.push_back(c);
  s.params.push_back(Num(3, "CHANNEL", 2, {channels, 1}, ch));
  if (!cal.empty()) s.params.push_back(Num(3, "CAL_MATRIX", 4, {6, 6, 1}, cal));
  for (const auto& a : analog_per_frame) {
    std::vector<double> row = {0, 0, 0, 0};  // the marker
    for (int k = 0; k < 2; ++k) row.insert(row.end(), a.begin(), a.end());  // 2 equal samples
    s.frames.push_back(row);
  }
  return s;
}

// Plate-frame reaction force F (on the subject) applied at surface point P
// (plate axes, mm, relative to the surface centre); O relative to the centre
// is `o` (mm, z positive = below the surface in the z-down plate frame).
std::vector<double> Type2Channels(V f, V p_mm, V o_mm) {
  // Channels carry what the plate measures, with moments in N·mm about O.
  const V r{p_mm.x - o_mm.x, p_mm.y - o_mm.y, 0.0 - o_mm.z};
  const V m = Cross(r, f);
  return {f.x, f.y, f.z, m.x, m.y, m.z};
}

// Lab position (m) of plate point (px, py) mm relative to the centre.
V LabOf(double px, double py) { return {(1000 - px) * 1e-3, (500 + py) * 1e-3, 0.0}; }

TEST(ForcePlate, Type2PointLoadGivesItsCopInTheLabFrame) {
  const V o{6.6, -8.4, 39.5};
  const std::vector<std::vector<double>> frames = {
      Type2Channels({12.0, -30.0, -700.0}, {120.0, -45.0, 0.0}, o),
      Type2Channels({-40.0, 25.0, -350.0}, {-210.0, 160.0, 0.0}, o),
      Type2Channels({0.0, 0.0, -5.0}, {0.0, 0.0, 0.0}, o)};  // below threshold
  const auto bytes = PlateSpec(2, 6, {o.x, o.y, o.z}, frames).Build();
  const auto file = c3d::ParseC3d(bytes, "plate2.c3d");
  const auto plates = ComputeForcePlates(file);
  ASSERT_EQ(plates.size(), 1u);
  const auto& t = plates[0];
  EXPECT_FALSE(t.sign_flipped);
  ASSERT_EQ(t.cop_m.size(), 3u);
  const V e0 = LabOf(120.0, -45.0), e1 = LabOf(-210.0, 160.0);
  EXPECT_NEAR(t.cop_m[0].x, e0.x, kCopTolerance_m);
  EXPECT_NEAR(t.cop_m[0].y, e0.y, kCopTolerance_m);
  EXPECT_NEAR(t.cop_m[0].z, e0.z, kCopTolerance_m);
  EXPECT_NEAR(t.cop_m[1].x, e1.x, kCopTolerance_m);
  EXPECT_NEAR(t.cop_m[1].y, e1.y, kCopTolerance_m);
  // Plate z is down, so a plate Fz of -700 N is 700 N up on the subject;
  // plate x is -lab X.
  EXPECT_NEAR(t.vertical_force_n[0], 700.0, kForceTolerance_n);
  EXPECT_NEAR(t.force_n[0].x, -12.0, kForceTolerance_n);
  EXPECT_NEAR(t.force_n[0].y, -30.0, kForceTolerance_n);
  EXPECT_TRUE(std::isnan(t.cop_m[2].x));
  EXPECT_TRUE(t.geometry.Contains(t.cop_m[0]));
  EXPECT_FALSE(t.geometry.Contains(Vec3{1.4, 0.5, 0.0}));
  // The same load with ORIGIN's z sign reversed (files disagree) and the
  // channels carrying the action force instead of the reaction.
  std::vector<std::vector<double>> negated = frames;
  for (auto& row : negated) {
    for (double& v : row) v = -v;
  }
  const auto bytes2 = PlateSpec(2, 6, {-o.x, -o.y, -o.z}, negated).Build();
  const auto t2 = ComputeForcePlates(c3d::ParseC3d(bytes2, "plate2b.c3d"))[0];
  EXPECT_TRUE(t2.sign_flipped);
  EXPECT_NEAR(t2.cop_m[0].x, e0.x, kCopTolerance_m);
  EXPECT_NEAR(t2.cop_m[0].y, e0.y, kCopTolerance_m);
  EXPECT_NEAR(t2.vertical_force_n[0], 700.0, kForceTolerance_n);
}

TEST(ForcePlate, ZeroBaselineIsSubtracted) {
  // Frames 1-2 carry only a channel offset (+15 N on Fz, +300 N·mm on Mx);
  // FORCE_PLATFORM:ZERO = (1, 2) removes it from the loaded frame 3.
  const V o{0.0, 0.0, 40.0};
  const std::vector<double> drift = {0.0, 0.0, 15.0, 300.0, 0.0, 0.0};
  auto loaded = Type2Channels({0.0, 0.0, -500.0}, {100.0, 50.0, 0.0}, o);
  for (size_t k = 0; k < 6; ++k) loaded[k] += drift[k];
  auto spec = PlateSpec(2, 6, {o.x, o.y, o.z}, {drift, drift, loaded});
  spec.params.push_back(Num(3, "ZERO", 2, {2}, {1, 2}));
  const auto t = ComputeForcePlates(c3d::ParseC3d(spec.Build(), "zero.c3d"))[0];
  const V e = LabOf(100.0, 50.0);
  EXPECT_NEAR(t.vertical_force_n[2], 500.0, kForceTolerance_n);
  EXPECT_NEAR(t.cop_m[2].x, e.x, kCopTolerance_m);
  EXPECT_NEAR(t.cop_m[2].y, e.y, kCopTolerance_m);
  EXPECT_NEAR(t.vertical_force_n[0], 0.0, kForceTolerance_n);
}

TEST(ForcePlate, Type4CalibrationMatrix) {
  // C (stored column-major, C(i,j) at i + 6j): diagonal gains with cross
  // talk from Fz into Mx and from Fx into Fy. raw is chosen; the wrench is
  // C·raw, computed here, and its CoP follows from the type-2 relations
  // solved for a known point: build raw so that C·raw is a known load.
  std::array<std::array<double, 6>, 6> c{};
  const double gain[6] = {2.0, 2.0, 4.0, 500.0, 500.0, 250.0};
  for (int i = 0; i < 6; ++i) c[static_cast<size_t>(i)][static_cast<size_t>(i)] = gain[i];
  c[1][0] = 0.1;   // Fy += 0.1 raw0
  c[3][2] = 3.0;   // Mx += 3 raw2
  std::vector<double> cal(36);
  for (size_t i = 0; i < 6; ++i) {
    for (size_t j = 0; j < 6; ++j) cal[i + 6 * j] = c[i][j];
  }
  const V o{0.0, 0.0, 40.0};
  const auto w = Type2Channels({20.0, -10.0, -600.0}, {-80.0, 55.0, 0.0}, o);
  // Solve C·raw = w (lower-triangular apart from the diagonal).
  std::vector<double> raw(6);
  raw[0] = w[0] / c[0][0];
  raw[1] = (w[1] - c[1][0] * raw[0]) / c[1][1];
  raw[2] = w[2] / c[2][2];
  raw[3] = (w[3] - c[3][2] * raw[2]) / c[3][3];
  raw[4] = w[4] / c[4][4];
  raw[5] = w[5] / c[5][5];
  const auto bytes = PlateSpec(4, 6, {o.x, o.y, o.z}, {raw}, cal).Build();
  const auto t = ComputeForcePlates(c3d::ParseC3d(bytes, "plate4.c3d"))[0];
  const V e = LabOf(-80.0, 55.0);
  EXPECT_NEAR(t.cop_m[0].x, e.x, kCopTolerance_m);
  EXPECT_NEAR(t.cop_m[0].y, e.y, kCopTolerance_m);
  EXPECT_NEAR(t.vertical_force_n[0], 600.0, 1e-2);
}

TEST(ForcePlate, Type3KistlerSensorLoadsWeightedMean) {
  // Sensors at (+a,+b), (-a,+b), (-a,-b), (+a,-b) mm in plate axes; pure
  // vertical sensor loads: the CoP is their load-weighted mean position.
  const double a = 210.0, b = 140.0;
  const double fz[4] = {-100.0, -300.0, -50.0, -150.0};
  const double sx[4] = {a, -a, -a, a}, sy[4] = {b, b, -b, -b};
  double px = 0, py = 0, total = 0;
  for (int i = 0; i < 4; ++i) {
    px += sx[i] * fz[i];
    py += sy[i] * fz[i];
    total += fz[i];
  }
  px /= total;
  py /= total;
  const std::vector<double> ch = {0.0, 0.0, 0.0, 0.0, fz[0], fz[1], fz[2], fz[3]};
  const auto bytes = PlateSpec(3, 8, {a, b, -45.0}, {ch}).Build();
  const auto t = ComputeForcePlates(c3d::ParseC3d(bytes, "plate3.c3d"))[0];
  const V e = LabOf(px, py);
  EXPECT_NEAR(t.cop_m[0].x, e.x, kCopTolerance_m);
  EXPECT_NEAR(t.cop_m[0].y, e.y, kCopTolerance_m);
  EXPECT_NEAR(t.vertical_force_n[0], 600.0, kForceTolerance_n);
}

TEST(ForcePlate, Type3ShearMovesCopBySurfaceHeight) {
  // A force F with shear at surface point P, 45 mm above the sensor plane:
  // the sensor loads that carry F and the moment P × F about the sensor
  // origin follow from statics here; the CoP must come back as P.
  const double a = 200.0, b = 150.0, h = 45.0;
  const V f{30.0, 0.0, -500.0};
  const V p{50.0, -20.0, -h};  // surface point relative to the sensor origin
  const V m = Cross(p, f);      // moment about O that the sensors must carry
  // Kistler relations: Mx = b(fz1+fz2-fz3-fz4), My = a(-fz1+fz2+fz3-fz4),
  // choose the symmetric solution with fz1+fz3 = fz2+fz4.
  const double s = f.z, u = m.x / b, v = m.y / a;
  // fz1+fz2 - (fz3+fz4) = u ; -fz1+fz2+fz3-fz4 = v ; sum = s ; fz1-fz2+fz3-fz4 = 0
  const double fz1 = (s + u - v) / 4, fz2 = (s + u + v) / 4, fz3 = (s - u + v) / 4,
               fz4 = (s - u - v) / 4;
  const std::vector<double> ch = {f.x / 2, f.x / 2, 0.0, 0.0, fz1, fz2, fz3, fz4};
  const auto bytes = PlateSpec(3, 8, {a, b, -h}, {ch}).Build();
  const auto t = ComputeForcePlates(c3d::ParseC3d(bytes, "plate3s.c3d"))[0];
  const V e = LabOf(p.x, p.y);
  EXPECT_NEAR(t.cop_m[0].x, e.x, kCopTolerance_m);
  EXPECT_NEAR(t.cop_m[0].y, e.y, kCopTolerance_m);
}

TEST(ForcePlate, BadGeometryNamesTheParameter) {
  auto spec = PlateSpec(7, 6, {0, 0, 40}, {{0, 0, 0, 0, 0, 0}});
  try {
    ComputeForcePlates(c3d::ParseC3d(spec.Build(), "bad.c3d"));
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("FORCE_PLATFORM:TYPE"), std::string::npos) << e.what();
  }
  ForcePlateOptions o;
  o.lab_up_axis = 5;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("lab_up_axis"), std::string::npos);
}

// Real recordings: the CoP of every loaded frame lies on the plate.
void ExpectCopOnPlates(const char* name, double min_loaded_fraction) {
  const auto path = std::filesystem::path(ANKLETUNE_REALDATA_DIR) / name;
  ANKLETUNE_REQUIRE_REALDATA(path);
  const auto file = c3d::ReadC3d(path);
  ForcePlateOptions options;
  options.min_vertical_force_n = 50.0;
  const auto plates = ComputeForcePlates(file, options);
  ASSERT_GE(plates.size(), 2u);
  size_t loaded = 0, inside = 0;
  for (const auto& t : plates) {
    EXPECT_FALSE(t.sign_flipped);
    for (size_t i = 0; i < t.cop_m.size(); ++i) {
      if (std::isnan(t.cop_m[i].x)) continue;
      ++loaded;
      if (t.geometry.Contains(t.cop_m[i])) ++inside;
    }
  }
  EXPECT_GT(static_cast<double>(loaded), min_loaded_fraction * static_cast<double>(file.frame_count));
  EXPECT_EQ(inside, loaded);
}

TEST(ForcePlateRealData, PlugInGaitCopOnPlates) { ExpectCopOnPlates("PiG_Motion3_FF.c3d", 0.3); }
TEST(ForcePlateRealData, TreadmillCopOnBelts) {
  ExpectCopOnPlates("gaitalytics_treadmill_events.c3d", 1.0);
}

}  // namespace
}  // namespace ankletune::datasets
