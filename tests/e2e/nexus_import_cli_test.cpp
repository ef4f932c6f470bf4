// `ankletune import` of a Vicon Nexus CSV export through the built binary.
// The export is written here from the format's description
// (datasets/nexus_csv.h) for a closed-form walk:
//   - Trajectories, 100 Hz, frames 1..200 (t = (frame - 1) / 100 s): the
//     pelvis (LASI/RASI/LPSI/RPSI) moves along lab +y at v = 1.2 m/s, height
//     0.95 m; the left foot moves with it; the right foot stands still with
//     its heel at (0.1, 1.0, 0.05) m and its toe 0.2 m ahead.
//   - Devices, 1000 Hz (10 sub frames per frame), one plate under the right
//     foot: the load on the plate is Fz = -F(t), a triangle rising from 0 at
//     0.5 s to 1000 N at 0.8 s and back to 0 at 1.1 s, at the sample time
//     t = k / 1000 s; the CoP moves from heel to toe, Cy = 1000 + 200 (t -
//     0.5) / 0.6 mm, Cx = 100 mm.
//   - Model Outputs, 100 Hz, frames 1..200: Pat01:LAnkleAngles X =
//     theta(t) = 10 sin(2 pi t) deg (Plug-in Gait: dorsiflexion positive),
//     Pat01:LAnkleMoment X = k theta(t) N.mm/kg, k = 50 N.mm/kg per deg
//     (plantarflexor positive); Y and Z a constant that must not be read;
//     no angle in frames 1-2 and no moment in frame 200 (gaps: left out).
//     With 70 kg the session's ankle is theta in rad and 70 k theta / 1000
//     N·m, a quasi-stiffness of 3.5 N·m/deg.
// The imported session's speed, contact times, peak and per-frame CoP are
// checked against the closed form: a frame's force is the mean over its 10
// samples, its CoP the force-weighted mean, the contact the run of frames
// whose mean force is at least 20 N (computed here from F(t)).
// Also: a flat CSV table with the same .csv extension still takes the CSV
// map path; `format = "nexus"` reads a Nexus export of any extension; a
// damaged export is refused naming file:line:column.
// Skipped when the binary has not been built.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "datasets/session_io.h"
#include "tests/e2e/ankletune_cli.h"

namespace {

namespace fs = std::filesystem;

using ankletune::test::AnkletuneBinary;
using ankletune::test::RunAnkletune;

constexpr double kSpeed_m_per_s = 1.2;
constexpr double kPeak_n = 1000.0;
constexpr double kMass_kg = 70.0;
constexpr double kK_Nmm_per_kg_deg = 50.0;
constexpr double kPi = 3.14159265358979323846;

// The closed form of the model outputs at frame time t.
double AngleDeg(double t) { return 10.0 * std::sin(2.0 * kPi * t); }
double MomentNmmPerKg(double t) { return kK_Nmm_per_kg_deg * AngleDeg(t); }

// The closed form of the plate: reaction F(t) in N and CoP AP in m.
double Load(double t) {
  if (t <= 0.5 || t >= 1.1) return 0.0;
  return t <= 0.8 ? kPeak_n * (t - 0.5) / 0.3 : kPeak_n * (1.1 - t) / 0.3;
}
double CopY_m(double t) { return 1.0 + 0.2 * (t - 0.5) / 0.6; }

std::string Row3(double x, double y, double z) {
  char b[96];
  std::snprintf(b, sizeof b, ",%.6f,%.6f,%.6f", x, y, z);
  return b;
}

std::string NexusExport() {
  std::string t = "Devices\r\n1000\r\n";
  const std::string plate = "Imported AMTI OR6 Series Force Plate #1";
  t += ",," + plate + " - Force,,," + plate + " - CoP,,\r\n";
  t += "Frame,Sub Frame,Fx,Fy,Fz,Cx,Cy,Cz\r\n,,N,N,N,mm,mm,mm\r\n";
  for (int frame = 1; frame <= 200; ++frame) {
    for (int sub = 0; sub < 10; ++sub) {
      const double ts = ((frame - 1) * 10 + sub) / 1000.0;
      const double f = Load(ts);
      t += std::to_string(frame) + "," + std::to_string(sub) + Row3(0.0, 0.0, -f) +
           (f > 0.0 ? Row3(100.0, 1000.0 * CopY_m(ts), 0.0) : std::string(",0,0,0")) + "\r\n";
    }
  }
  t += "\r\nTrajectories\r\n100\r\n";
  const char* names[] = {"LASI", "RASI", "LPSI", "RPSI", "LHEE", "RHEE", "LTOE", "R_TOE"};
  t += ",";
  for (const char* n : names) t += std::string(",Pat01:") + n + ",,";
  t += "\r\nFrame,Sub Frame";
  for (int m = 0; m < 8; ++m) t += ",X,Y,Z";
  t += "\r\n,";
  for (int m = 0; m < 8; ++m) t += ",mm,mm,mm";
  t += "\r\n";
  for (int frame = 1; frame <= 200; ++frame) {
    const double ts = (frame - 1) / 100.0, y = 1000.0 * (0.2 + kSpeed_m_per_s * ts);
    t += std::to_string(frame) + ",0" + Row3(-120, y + 100, 950) + Row3(120, y + 100, 950) +
         Row3(-80, y - 100, 950) + Row3(80, y - 100, 950) + Row3(-100, y - 100, 50) +
         Row3(100, 1000, 50) + Row3(-100, y + 100, 50) + Row3(100, 1200, 50) + "\r\n";
  }
  t += "\r\nModel Outputs\r\n100\r\n,,Pat01:LAnkleAngles,,,Pat01:LAnkleMoment,,\r\n";
  t += "Frame,Sub Frame,X,Y,Z,X,Y,Z\r\n,,deg,deg,deg,N.mm/kg,N.mm/kg,N.mm/kg\r\n";
  for (int frame = 1; frame <= 200; ++frame) {
    const double ts = (frame - 1) / 100.0;
    // Frames 1-2 without an angle, 200 without a moment: the gaps Plug-in
    // Gait leaves at a trial's ends.
    const std::string angle = frame <= 2 ? ",,77.000000,77.000000" : Row3(AngleDeg(ts), 77.0, 77.0);
    const std::string moment = frame == 200 ? ",,77.000000,77.000000" : Row3(MomentNmmPerKg(ts), 77.0, 77.0);
    t += std::to_string(frame) + ",0" + angle + moment + "\r\n";
  }
  return t;
}

// The left (prosthetic) ankle from the Model Outputs, Plug-in Gait's signs.
const char* const kAnkleMap =
    "[prosthesis.left]\n"
    "ankle_angle = { output = \"Pat01:LAnkleAngles\", component = \"X\", sign = \"dorsiflexion_positive\" }\n"
    "ankle_moment = { output = \"Pat01:LAnkleMoment\", sign = \"plantarflexion_positive\" }\n";

const char* const kNexusMap =
    "[subject]\nmass_kg = 70\nleg_length_m = 0.9\nprosthetic_side = \"left\"\n"
    "[markers]\nRTOE = \"Pat01:R_TOE\"\n"
    "[events]\nsource = \"detect\"\n";

class NexusImportCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(AnkletuneBinary())) GTEST_SKIP() << "ankletune binary not built: " << AnkletuneBinary();
    dir_ = fs::path(ANKLETUNE_BINARY_DIR) /
           ("e2e_nexus_import_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  void Write(const std::string& name, const std::string& text) {
    std::ofstream(dir_ / name, std::ios::binary) << text;
  }
  ankletune::test::CliResult Import(const std::string& input, const std::string& map) {
    return RunAnkletune("import '" + (dir_ / input).string() + "' --map '" + (dir_ / map).string() +
                        "' --out '" + (dir_ / "session").string() + "' --report '" +
                        (dir_ / "report.json").string() + "'");
  }
  fs::path dir_;
};

TEST_F(NexusImportCli, ClosedFormWalkFromAnExportWithACsvExtension) {
  Write("walk.csv", NexusExport());
  Write("nexus.toml", kNexusMap);  // no format: told by the first line
  const auto r = Import("walk.csv", "nexus.toml");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  std::ifstream rj(dir_ / "report.json");
  const auto report = nlohmann::json::parse(rj, nullptr, false);
  ASSERT_FALSE(report.is_discarded());
  EXPECT_EQ(report["axes"], "ml=+x ap=+y vt=+z");
  EXPECT_EQ(report["markers"]["RTOE"], "R_TOE");  // the map's name, prefix stripped
  EXPECT_EQ(report["markers"]["LASI"], "LASI");   // the file's, prefix stripped
  EXPECT_NEAR(report["speed_m_per_s"].get<double>(), kSpeed_m_per_s, 1e-6);

  // Frame i's force: the mean of F over its samples 10 i .. 10 i + 9.
  const auto frame_force = [](int i) {
    double sum = 0.0;
    for (int k = 10 * i; k < 10 * i + 10; ++k) sum += Load(k / 1000.0);
    return sum / 10.0;
  };
  int first = -1, last = -1;
  double peak = 0.0;
  for (int i = 0; i < 200; ++i) {
    if (frame_force(i) >= 20.0) {
      if (first < 0) first = i;
      last = i;
    }
    peak = std::max(peak, frame_force(i));
  }
  ASSERT_EQ(first, 51);  // 48.3 N; frame 50 carries 15 N
  ASSERT_EQ(last, 108);
  ASSERT_EQ(report["contacts"].size(), 1u);
  const auto& c = report["contacts"][0];
  EXPECT_EQ(c["foot"], "right");
  EXPECT_NEAR(c["start_s"].get<double>(), first / 100.0, 1e-9);
  EXPECT_NEAR(c["end_s"].get<double>(), last / 100.0, 1e-9);
  EXPECT_EQ(c["frames"].get<int>(), last - first + 1);
  EXPECT_NEAR(c["peak_force_n"].get<double>(), peak, 1e-6);
  EXPECT_NEAR(peak, 985.0, 1e-9);

  const auto s = ankletune::datasets::ReadSession(dir_ / "session");
  EXPECT_NEAR(s.meta.marker_rate_hz, 100.0, 1e-12);
  EXPECT_NEAR(s.meta.speed_m_per_s, kSpeed_m_per_s, 1e-6);
  ASSERT_EQ(s.cop.size(), 200u);
  for (int i = first; i <= last; ++i) {
    double sf = 0.0, sfc = 0.0;
    for (int k = 10 * i; k < 10 * i + 10; ++k) {
      sf += Load(k / 1000.0);
      sfc += Load(k / 1000.0) * CopY_m(k / 1000.0);
    }
    EXPECT_NEAR(s.cop.right.force_vt_n[i], sf / 10.0, 0.006) << i;  // cop.csv: 0.01 N
    EXPECT_NEAR(s.cop.right.cop_ap_m[i], sfc / sf, 1e-5) << i;
    EXPECT_NEAR(s.cop.right.cop_ml_m[i], 0.1, 1e-5) << i;
    EXPECT_TRUE(std::isnan(s.cop.left.cop_ap_m[i])) << i;
  }
  EXPECT_TRUE(std::isnan(s.cop.right.cop_ap_m[first - 1]));
  EXPECT_TRUE(std::isnan(s.cop.right.cop_ap_m[last + 1]));
  // Markers: session axes = lab axes here; the left heel moves at v.
  const auto* lhee = s.markers.Find("LHEE");
  ASSERT_NE(lhee, nullptr);
  EXPECT_NEAR(lhee->position_m[150].y - lhee->position_m[50].y, kSpeed_m_per_s, 1e-6);
}

// The ankle angle and moment of the prosthetic side from Model Outputs:
// deg -> rad, N.mm/kg x 70 kg -> N·m, read back from prosthesis.csv (4
// decimals of deg and N·m) against the closed form, and the moment-angle
// slope equal to k x mass.
TEST_F(NexusImportCli, AnkleAngleAndMomentFromModelOutputs) {
  Write("walk.csv", NexusExport());
  Write("nexus.toml", std::string(kNexusMap) + kAnkleMap);
  const auto r = Import("walk.csv", "nexus.toml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = ankletune::datasets::ReadSession(dir_ / "session");
  ASSERT_EQ(s.prosthesis.size(), 197u);  // frames 3..199
  std::ifstream rj(dir_ / "report.json");
  const auto report = nlohmann::json::parse(rj, nullptr, false);
  ASSERT_FALSE(report.is_discarded());
  bool gap_note = false;
  for (const auto& n : report["notes"]) {
    gap_note |= n.get<std::string>().find("ankle: 3 of 200 Model Outputs frames have a gap") == 0;
  }
  EXPECT_TRUE(gap_note) << report["notes"].dump();
  EXPECT_EQ(s.meta.subject.prosthetic_side, ankletune::datasets::Side::kLeft);
  double sxy = 0.0, sxx = 0.0;
  for (size_t i = 0; i < 197; ++i) {
    const double t = static_cast<double>(i + 2) / 100.0;
    EXPECT_NEAR(s.prosthesis.time_s[i], t, 1e-9) << i;
    EXPECT_NEAR(s.prosthesis.ankle_angle_rad[i], AngleDeg(t) * kPi / 180.0, 1e-6) << i;  // 5e-5 deg
    EXPECT_NEAR(s.prosthesis.ankle_moment_nm[i], MomentNmmPerKg(t) * 1e-3 * kMass_kg, 6e-5) << i;
    const double deg = s.prosthesis.ankle_angle_rad[i] * 180.0 / kPi;
    sxy += deg * s.prosthesis.ankle_moment_nm[i];
    sxx += deg * deg;
  }
  // Least-squares slope through the origin of the imported curve.
  EXPECT_NEAR(sxy / sxx, kK_Nmm_per_kg_deg * 1e-3 * kMass_kg, 1e-4);  // 3.5 N·m/deg
}

// `ankletune analyze` on the imported session: one left stance from 0.70 s
// to 1.40 s (events from a CSV); its controlled-dorsiflexion phase runs from
// the plantarflexion peak (theta minimum, t = 0.75 s, 7.14 % of stance) to
// the dorsiflexion peak (t = 1.25 s, 78.57 %), where M = 3.5 N·m/deg x theta
// exactly, so the quasi-stiffness is the closed-form slope (tolerance: the
// 4 decimals of prosthesis.csv, ~1e-5 N·m/deg).
TEST_F(NexusImportCli, AnalyzeGivesTheClosedFormQuasiStiffness) {
  Write("walk.csv", NexusExport());
  Write("ev.csv", "lhs,lto\n0.70,1.40\n");
  std::string map = std::string(kNexusMap) + kAnkleMap;
  map.replace(map.find("source = \"detect\"\n"), 18,
              "source = \"csv\"\nfile = \"ev.csv\"\nleft_foot_strike = \"lhs\"\nleft_toe_off = \"lto\"\n");
  Write("nexus.toml", map);
  const auto r = Import("walk.csv", "nexus.toml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto a = RunAnkletune("analyze '" + (dir_ / "session").string() + "' --out '" +
                              (dir_ / "analysis").string() + "' --events recorded --no-stability --bootstrap 10");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  std::ifstream aj(dir_ / "analysis" / "analysis.json");
  const auto analysis = nlohmann::json::parse(aj, nullptr, false);
  ASSERT_FALSE(analysis.is_discarded());
  const auto& cd = analysis["controlled_dorsiflexion"];
  ASSERT_TRUE(cd["computed"].get<bool>()) << cd.dump();
  EXPECT_EQ(cd["side"], "left");
  EXPECT_EQ(cd["n_stances"].get<int>(), 1);
  EXPECT_NEAR(cd["median_nm_per_deg"].get<double>(), kK_Nmm_per_kg_deg * 1e-3 * kMass_kg, 1e-4);
  EXPECT_NEAR(cd["phase_start_pct_of_stance"].get<double>(), 100.0 * 0.05 / 0.70, 1e-6);
  EXPECT_NEAR(cd["phase_end_pct_of_stance"].get<double>(), 100.0 * 0.55 / 0.70, 1e-6);
}

// The map's sign and unit rules, and errors naming the map key.
TEST_F(NexusImportCli, AnkleSignsAndMissingOutputsNameTheMapKey) {
  Write("walk.csv", NexusExport());
  // The angle declared plantarflexion-positive: stored negated.
  std::string flipped = std::string(kNexusMap) + kAnkleMap;
  flipped.replace(flipped.find("\"dorsiflexion_positive\""), 23, "\"plantarflexion_positive\"");
  Write("flipped.toml", flipped);
  ASSERT_EQ(Import("walk.csv", "flipped.toml").exit_code, 0);
  const auto s = ankletune::datasets::ReadSession(dir_ / "session");
  ASSERT_EQ(s.prosthesis.size(), 197u);
  EXPECT_NEAR(s.prosthesis.time_s[23], 0.25, 1e-9);
  EXPECT_NEAR(s.prosthesis.ankle_angle_rad[23], -10.0 * kPi / 180.0, 1e-6);  // t = 0.25 s
  EXPECT_NEAR(s.prosthesis.ankle_moment_nm[23], 500.0 * 1e-3 * kMass_kg, 6e-5);
  fs::remove_all(dir_ / "session");

  const auto refused = [&](const std::string& map, const std::string& expected) {
    Write("bad.toml", map);
    const auto r = Import("walk.csv", "bad.toml");
    EXPECT_NE(r.exit_code, 0) << map;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "session")) << "nothing written on bad input";
  };
  std::string missing = std::string(kNexusMap) + kAnkleMap;
  missing.replace(missing.find("LAnkleMoment"), 12, "LAnkleMomnt");
  refused(missing, "prosthesis.left.ankle_moment.output: 'Pat01:LAnkleMomnt' is not in the Model Outputs "
                   "block");
  std::string component = std::string(kNexusMap) + kAnkleMap;
  component.replace(component.find("component = \"X\""), 15, "component = \"W\"");
  refused(component, "prosthesis.left.ankle_angle.component: 'W' is not a component of 'LAnkleAngles'");
  // A per-kg moment without a given mass.
  std::string no_mass = std::string(kNexusMap) + kAnkleMap;
  no_mass.replace(no_mass.find("mass_kg = 70\n"), 13, "");
  refused(no_mass, "prosthesis.left.ankle_moment: 'LAnkleMoment' X in ");
  // A CSV column in a Nexus import, a unit given with output.
  std::string column = std::string(kNexusMap) + kAnkleMap;
  column.replace(column.find("output = \"Pat01:LAnkleMoment\""), 29, "column = \"m\", unit = \"Nmm\"");
  refused(column, "prosthesis.left.ankle_moment: column 'm' names a CSV column");
  std::string unit = std::string(kNexusMap) + kAnkleMap;
  unit.replace(unit.find("component = \"X\""), 15, "unit = \"deg\"");
  refused(unit, "prosthesis.left.ankle_angle.unit: not with output");
}

TEST_F(NexusImportCli, FormatNexusReadsAnyExtensionAndErrorsNameLineAndColumn) {
  Write("walk.txt", NexusExport());
  Write("nexus.toml", std::string("format = \"nexus\"\n") + kNexusMap);
  const auto ok = Import("walk.txt", "nexus.toml");
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  EXPECT_EQ(ankletune::datasets::ReadSession(dir_ / "session").cop.size(), 200u);
  fs::remove_all(dir_ / "session");

  // Frame 3 of Trajectories: line 5 + 2000 + 1 (blank) + 5 + 3; LASI Y in column 4.
  std::string bad = NexusExport();
  const std::string row = "\r\n3,0,-120.000000,";
  const size_t at = bad.find(row);
  ASSERT_NE(at, std::string::npos);
  bad.replace(at + row.size(), 1, "x");
  Write("bad.csv", bad);
  Write("auto.toml", kNexusMap);
  const auto r = Import("bad.csv", "auto.toml");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("bad.csv:2014:4:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "session")) << "nothing written on bad input";
}

// A flat CSV table (one header row, time and marker columns) with a .csv
// extension goes the CSV map path, as before.
TEST_F(NexusImportCli, FlatCsvStillTakesTheCsvPath) {
  std::string csv = "t,LASI_x,LASI_y,LASI_z,LHEE_x,LHEE_y,LHEE_z,LTOE_x,LTOE_y,LTOE_z\n";
  for (int i = 0; i < 200; ++i) {
    const double t = i / 100.0, y = kSpeed_m_per_s * t;
    char b[200];
    std::snprintf(b, sizeof b, "%.4f,0.1,%.6f,1.0,0.1,%.6f,0.05,0.1,%.6f,0.05\n", t, y, y - 0.1, y + 0.1);
    csv += b;
  }
  Write("flat.csv", csv);
  const std::string flat_map =
        "[subject]\nmass_kg = 70\nleg_length_m = 0.9\nprosthetic_side = \"left\"\n"
        "[axes]\nml = \"+x\"\nap = \"+y\"\nvt = \"+z\"\n[csv]\ntime_column = \"t\"\n"
        "[markers.LASI]\nx = \"LASI_x\"\ny = \"LASI_y\"\nz = \"LASI_z\"\nunit = \"m\"\n"
        "[markers.LHEE]\nx = \"LHEE_x\"\ny = \"LHEE_y\"\nz = \"LHEE_z\"\nunit = \"m\"\n"
        "[markers.LTOE]\nx = \"LTOE_x\"\ny = \"LTOE_y\"\nz = \"LTOE_z\"\nunit = \"m\"\n"
        "[events]\nsource = \"detect\"\n";
  Write("flat.toml", flat_map);
  const auto r = Import("flat.csv", "flat.toml");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto s = ankletune::datasets::ReadSession(dir_ / "session");
  const auto* lasi = s.markers.Find("LASI");
  ASSERT_NE(lasi, nullptr);
  EXPECT_NEAR(lasi->position_m[100].y, kSpeed_m_per_s * 1.0, 1e-6);
  EXPECT_NEAR(s.meta.speed_m_per_s, kSpeed_m_per_s, 1e-6);
  fs::remove_all(dir_ / "session");

  // A Nexus Model Output named in a CSV table's map: refused naming the key.
  Write("output.toml", flat_map +
                           "[prosthesis.left]\n"
                           "ankle_angle = { output = \"LAnkleAngles\", sign = \"dorsiflexion_positive\" }\n"
                           "ankle_moment = { column = \"LASI_x\", unit = \"N.m\", sign = \"plantarflexion_positive\" }\n");
  const auto bad = Import("flat.csv", "output.toml");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("output.toml: prosthesis.left.ankle_angle: output 'LAnkleAngles' names a Nexus "
                            "Model Output, but "),
            std::string::npos)
      << bad.output;
  EXPECT_FALSE(fs::exists(dir_ / "session"));
}

}  // namespace
