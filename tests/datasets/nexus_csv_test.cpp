#include "datasets/nexus_csv.h"

#include <gtest/gtest.h>

#include <cmath>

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

}  // namespace
}  // namespace ankletune::datasets
