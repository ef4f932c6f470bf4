#include "datasets/nexus_csv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "datasets/gap_fill.h"
#include "datasets/input_error.h"
#include "tests/datasets/dataset_test_util.h"

namespace ankletune::datasets {
namespace {

using testing::ScratchDir;
using testing::WriteText;

constexpr double kTolerance = 1e-12;

// Written from the format's description: a Devices block first (it must be
// skipped), then Trajectories with two markers of subject "Pat01", CRLF line
// ends as Nexus writes them on Windows, and gaps as empty cells.
const char* const kExport =
    "Devices\r\n"
    "1000\r\n"
    ",,Force Plate 1 - Force,,\r\n"
    "Frame,Sub Frame,Fx,Fy,Fz\r\n"
    ",,N,N,N\r\n"
    "1,0,0.1,0.2,500\r\n"
    "\r\n"
    "Trajectories\r\n"
    "100\r\n"
    ",,Pat01:LASIS,,,Pat01:RHEE,,\r\n"
    "Frame,Sub Frame,X,Y,Z,X,Y,Z\r\n"
    ",,mm,mm,mm,mm,mm,mm\r\n"
    "11,0,100,200,900,10,20,30\r\n"
    "12,0,101,201,901,,,\r\n"
    "13,0,102,202,902,,,\r\n"
    "14,0,103,203,903,13,23,33\r\n"
    "15,0,104,204,904,14,24,34\r\n"
    "16,0,105,205,905,15,25,35\r\n"
    "\r\n"
    "Model Outputs\r\n"
    "100\r\n";

TEST(NexusCsvTest, ReadsTrajectoriesWithGapsAndMapsNames) {
  const NexusTrajectories n =
      ParseNexusTrajectories(kExport, "trial.csv", {{"LASI", "LASIS"}, {"RASI", "RASIS"}});
  EXPECT_NEAR(n.rate_hz, 100.0, kTolerance);
  ASSERT_EQ(n.markers.size(), 6u);
  // Frame 11 at 100 Hz: (11 - 1) / 100 s.
  EXPECT_NEAR(n.markers.time_s[0], 0.10, kTolerance);
  EXPECT_NEAR(n.markers.time_s[5], 0.15, kTolerance);
  ASSERT_EQ(n.markers.markers.size(), 2u);
  EXPECT_EQ(n.markers.markers[0].name, "LASI");   // renamed to its role
  EXPECT_EQ(n.markers.markers[1].name, "RHEE");   // prefix stripped, unmapped
  EXPECT_NEAR(n.markers.markers[0].position_m[2].y, 0.202, kTolerance);
  EXPECT_NEAR(n.markers.markers[1].position_m[0].z, 0.030, kTolerance);
  EXPECT_TRUE(std::isnan(n.markers.markers[1].position_m[1].x));
  EXPECT_TRUE(std::isnan(n.markers.markers[1].position_m[2].z));

  // The gap is linear in the data, so the cubic fill gives 11,21,31 / 12,22,32 mm.
  MarkerSet set = n.markers;
  const GapReport r = FillMarkerGaps(&set);
  ASSERT_EQ(r.filled.size(), 1u);
  EXPECT_EQ(r.filled[0].marker, "RHEE");
  EXPECT_EQ(r.filled[0].length_frames, 2u);
  EXPECT_NEAR(r.filled[0].start_time_s, 0.11, kTolerance);
  EXPECT_NEAR(set.markers[1].position_m[1].x, 0.011, 1e-12);
  EXPECT_NEAR(set.markers[1].position_m[2].z, 0.032, 1e-12);
}

TEST(NexusCsvTest, ReadsFromDisk) {
  ScratchDir tmp;
  WriteText(tmp.path() / "t.csv", kExport);
  EXPECT_EQ(ReadNexusTrajectories(tmp.path() / "t.csv").markers.markers[0].name, "LASIS");
  EXPECT_INPUT_ERROR(ReadNexusTrajectories(tmp.path() / "u.csv"), "u.csv: missing file");
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(NexusCsvTest, FormatErrorsNameLineAndColumn) {
  EXPECT_INPUT_ERROR(ParseNexusTrajectories("Frame,X\n1,2\n", "a.csv"),
                     "a.csv: no 'Trajectories' line");
  EXPECT_INPUT_ERROR(ParseNexusTrajectories(Replace(kExport, "Trajectories\r\n100", "Trajectories\r\nfast"), "a.csv"),
                     "a.csv:9:1: frame rate 'fast'");
  EXPECT_INPUT_ERROR(
      ParseNexusTrajectories(Replace(kExport, ",,Pat01:LASIS,,,Pat01:RHEE", ",,Pat01:LASIS,,Pat01:RHEE,"), "a.csv"),
      "a.csv:10:5: marker name 'Pat01:RHEE' does not start an X,Y,Z triplet");
  EXPECT_INPUT_ERROR(
      ParseNexusTrajectories(Replace(kExport, "Frame,Sub Frame,X,Y,Z,X,Y,Z", "Frame,Sub Frame,X,Y,Z,X,Z,Y"), "a.csv"),
      "a.csv:11:7: axis 'Z', expected 'Y' for marker 'RHEE'");
  EXPECT_INPUT_ERROR(
      ParseNexusTrajectories(Replace(kExport, ",,mm,mm,mm,mm,mm,mm", ",,mm,mm,mm,m,m,m"), "a.csv"),
      "a.csv:12:6: unit 'm' for marker 'RHEE', expected 'mm'");
  EXPECT_INPUT_ERROR(
      ParseNexusTrajectories(Replace(kExport, "14,0,103,203,903", "14,0,103,2o3,903"), "a.csv"),
      "a.csv:16:4: marker 'LASIS' Y: '2o3' is not a number");
  EXPECT_INPUT_ERROR(
      ParseNexusTrajectories(Replace(kExport, "14,0,103", "12,0,103"), "a.csv"),
      "a.csv:16:1: column 'Frame': frame 12 after frame 13, expected increasing");
  EXPECT_INPUT_ERROR(
      ParseNexusTrajectories(Replace(kExport, "11,0,100,200,900,10,20,30\r\n", "\r\n"), "a.csv"),
      "no frames after the units row");
}

// A full export written from the format's description (Vicon Nexus 2 "Export
// CSV"): a Devices block at 1000 Hz — 10 rows (Sub Frame 0-9) per 100 Hz
// camera frame — with one AMTI plate (Force N, Moment N.mm, CoP mm) and a
// two-channel EMG device; a Model Outputs block (Plug-in Gait LAnkleAngles in
// deg, LAnkleMoment in N.mm/kg, one gap); a Trajectories block. Values are
// closed forms of the sample index so every conversion can be checked.
std::string FullExport() {
  std::string t = "Devices\r\n1000\r\n";
  const std::string plate = "Imported AMTI OR6 Series Force Plate #1";
  t += ",," + plate + " - Force,,," + plate + " - Moment,,," + plate + " - CoP,,,Delsys - Voltage,\r\n";
  t += "Frame,Sub Frame,Fx,Fy,Fz,Mx,My,Mz,Cx,Cy,Cz,TA,SOL\r\n";
  t += ",,N,N,N,N.mm,N.mm,N.mm,mm,mm,mm,mV,V\r\n";
  for (int frame = 1; frame <= 3; ++frame) {
    for (int sub = 0; sub < 10; ++sub) {
      const int k = (frame - 1) * 10 + sub;
      char row[256];
      std::snprintf(row, sizeof row, "%d,%d,1.5,-2,%d,%d,-3000,250,%d,400,0,%d,0.25\r\n", frame,
                    sub, -(600 + k), 5000 + k, 100 + k, k);
      t += row;
    }
  }
  t += "\r\nModel Outputs\r\n100\r\n";
  t += ",,Pat01:LAnkleAngles,,,Pat01:LAnkleMoment,,\r\n";
  t += "Frame,Sub Frame,X,Y,Z,X,Y,Z\r\n";
  t += ",,deg,deg,deg,N.mm/kg,N.mm/kg,N.mm/kg\r\n";
  t += "1,0,10,-5,2,1500,0,-20\r\n2,0,12,,2,1600,0,-20\r\n3,0,14,-5,2,1700,0,-20\r\n";
  t += "\r\nTrajectories\r\n100\r\n,,Pat01:LHEE,,\r\nFrame,Sub Frame,X,Y,Z\r\n,,mm,mm,mm\r\n";
  t += "1,0,100,200,50\r\n2,0,110,200,50\r\n3,0,120,200,50\r\n";
  return t;
}

TEST(NexusCsvTest, ReadsDevicesModelOutputsAndTrajectories) {
  const NexusExport x = ParseNexusCsv(FullExport(), "full.csv", {{"LHEE", "LHEE"}});
  ASSERT_TRUE(x.devices && x.model_outputs && x.trajectories);

  const NexusDevices& d = *x.devices;
  EXPECT_NEAR(d.rate_hz, 1000.0, kTolerance);
  EXPECT_EQ(d.sub_frames, 10u);
  ASSERT_EQ(d.time_s.size(), 30u);
  // Sample k = (frame - 1) · 10 + sub frame, at k / 1000 s: frame 2, sub 3 -> 13.
  for (size_t k = 0; k < 30; ++k) EXPECT_DOUBLE_EQ(d.time_s[k], static_cast<double>(k) / 1000.0) << k;
  ASSERT_EQ(d.plates.size(), 1u);
  const NexusForcePlate& p = d.plates[0];
  EXPECT_EQ(p.name, "Imported AMTI OR6 Series Force Plate #1");
  ASSERT_EQ(p.force_n.size(), 30u);
  ASSERT_EQ(p.moment_nm.size(), 30u);
  ASSERT_EQ(p.cop_m.size(), 30u);
  EXPECT_NEAR(p.force_n[13].x, 1.5, kTolerance);
  EXPECT_NEAR(p.force_n[13].z, -613.0, kTolerance);      // as exported: the load on the plate
  EXPECT_NEAR(p.moment_nm[13].x, 5.013, kTolerance);     // 5013 N.mm
  EXPECT_NEAR(p.moment_nm[13].y, -3.0, kTolerance);
  EXPECT_NEAR(p.cop_m[13].x, 0.113, kTolerance);         // 113 mm
  EXPECT_NEAR(p.cop_m[13].y, 0.400, kTolerance);
  ASSERT_EQ(d.channels.size(), 2u);
  EXPECT_EQ(d.channels[0].device, "Delsys - Voltage");
  EXPECT_EQ(d.channels[0].component, "TA");
  EXPECT_EQ(d.channels[0].unit_si, "V");
  EXPECT_NEAR(d.channels[0].values[13], 0.013, kTolerance);  // 13 mV
  EXPECT_NEAR(d.channels[1].values[29], 0.25, kTolerance);

  const NexusModelOutputs& m = *x.model_outputs;
  EXPECT_NEAR(m.rate_hz, 100.0, kTolerance);
  ASSERT_EQ(m.time_s.size(), 3u);
  EXPECT_DOUBLE_EQ(m.time_s[2], 0.02);
  ASSERT_EQ(m.outputs.size(), 2u);
  const NexusModelOutput* angle = m.Find("LAnkleAngles");
  const NexusModelOutput* moment = m.Find("LAnkleMoment");
  ASSERT_NE(angle, nullptr);
  ASSERT_NE(moment, nullptr);
  EXPECT_EQ(angle->components, (std::vector<std::string>{"X", "Y", "Z"}));
  EXPECT_EQ(angle->units_si[0], "rad");
  EXPECT_NEAR(angle->values[0][2], 14.0 * M_PI / 180.0, kTolerance);
  EXPECT_TRUE(std::isnan(angle->values[1][1]));         // the gap
  EXPECT_EQ(moment->units_si[0], "N·m/kg");
  EXPECT_NEAR(moment->values[0][1], 1.6, kTolerance);  // 1600 N.mm/kg
  EXPECT_NEAR(moment->values[2][0], -0.020, kTolerance);

  ASSERT_EQ(x.trajectories->markers.markers.size(), 1u);
  EXPECT_NEAR(x.trajectories->markers.markers[0].position_m[2].x, 0.120, kTolerance);
  // The trajectory-only reader still finds its block in the full export.
  EXPECT_EQ(ParseNexusTrajectories(FullExport(), "full.csv").markers.size(), 3u);

  ScratchDir tmp;
  WriteText(tmp.path() / "f.csv", FullExport());
  EXPECT_EQ(ReadNexusCsv(tmp.path() / "f.csv").devices->plates.size(), 1u);
  EXPECT_INPUT_ERROR(ReadNexusCsv(tmp.path() / "g.csv"), "g.csv: missing file");
}

TEST(NexusCsvTest, DevicesAndModelOutputsErrorsNameLineAndColumn) {
  const std::string f = FullExport();
  EXPECT_INPUT_ERROR(ParseNexusCsv("Frame,X\n1,2\n", "a.csv"),
                     "a.csv: no 'Trajectories', 'Model Outputs' or 'Devices' line");
  EXPECT_INPUT_ERROR(ParseNexusCsv(Replace(f, ",,N,N,N,N.mm", ",,N,N,furlong,N.mm"), "a.csv"),
                     "a.csv:5:5: unit 'furlong' of Imported AMTI OR6 Series Force Plate #1 - Force Fz");
  EXPECT_INPUT_ERROR(ParseNexusCsv(Replace(f, "Frame,Sub Frame,Fx,Fy,Fz", "Frame,Sub Frame,Fx,Fz,Fy"), "a.csv"),
                     "a.csv:3: Devices 'Imported AMTI OR6 Series Force Plate #1 - Force': columns Fz",
                     "expected Fx,Fy,Fz in N");
  EXPECT_INPUT_ERROR(ParseNexusCsv(Replace(f, "2,3,1.5", "2,3.5,1.5"), "a.csv"),
                     "a.csv:19:2: column 'Sub Frame': '3.5', expected a non-negative integer");
  EXPECT_INPUT_ERROR(ParseNexusCsv(Replace(f, "2,3,1.5", "2,1,1.5"), "a.csv"),
                     "a.csv:19:1: frame 2 sub frame 1 after frame 2 sub frame 2, expected increasing");
  EXPECT_INPUT_ERROR(ParseNexusCsv(Replace(f, "2,0,12,,2", "2,1,12,,2"), "a.csv"),
                     "Model Outputs: frame 2 sub frame 1, expected one row per frame");
  EXPECT_INPUT_ERROR(ParseNexusCsv(Replace(f, "1,0,10,-5", "1,0,1o,-5"), "a.csv"),
                     "a.csv:42:3: Pat01:LAnkleAngles X: '1o' is not a number");
  // 1000 Hz with 10 sub frames per frame is 100 frames/s: not 50.
  EXPECT_INPUT_ERROR(ParseNexusCsv(Replace(f, "Trajectories\r\n100", "Trajectories\r\n50"), "a.csv"),
                     "Devices at 1000 Hz with 10 sub frames per frame imply 100 frames/s, but "
                     "Trajectories are at 50 Hz");
  EXPECT_INPUT_ERROR(ParseNexusCsv(f + "\r\nDevices\r\n1000\r\n", "a.csv"), "a second 'Devices' block");
}

}  // namespace
}  // namespace ankletune::datasets
