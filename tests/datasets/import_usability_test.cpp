// A lab's own recordings in without workarounds: the real Moore et al. CSV
// and PiG C3D through the bundled maps, and small tables written here.
//   - subject values come from the recording, the map or a flag; what none
//     gives is listed as assumed (report and session.toml);
//   - unit mistakes are refused with a message naming them;
//   - time-stamp gaps are reported with their lengths (counted here from the
//     file's own time column);
//   - a force mat's vertical force + 2-D CoP is a complete CoP map;
//   - a Nexus "Subject:" label prefix does not stop a marker being found.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "datasets/c3d_reader.h"
#include "datasets/column_map.h"
#include "datasets/csv_table.h"
#include "datasets/import.h"
#include "datasets/input_error.h"
#include "datasets/session_io.h"
#include "tests/realdata.h"

namespace ankletune::datasets {
namespace {

const std::filesystem::path kMoore = test::RealDataFile("moore2013_UnpertPre_data.csv");

std::string MooreMapText() {
  std::ifstream in(std::filesystem::path(ANKLETUNE_SOURCE_DIR) /
                   "datasets/example/maps/moore2013_treadmill.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

Session ImportMoore(const std::string& map_text, ImportReport* r, const ImportOptions& o = {}) {
  return ImportRecording(kMoore, ParseImportMap(map_text, "moore.toml"), r, o);
}

bool Assumed(const Session& s, const std::string& key) {
  return std::find(s.meta.assumed.begin(), s.meta.assumed.end(), key) != s.meta.assumed.end();
}

TEST(ImportUsability, MooreMapCarriesTheSubjectsMass) {
  ANKLETUNE_REQUIRE_REALDATA(kMoore);
  ImportReport r;
  const Session s = ImportMoore(MooreMapText(), &r);
  EXPECT_EQ(s.meta.subject.mass_kg, 79.4);  // README of the recordings
  EXPECT_FALSE(Assumed(s, "subject.mass_kg"));
  EXPECT_FALSE(Assumed(s, "speed_m_per_s"));  // from the belt columns
}

TEST(ImportUsability, MissingMassIsAssumedSaidAndTakenFromTheFlag) {
  ANKLETUNE_REQUIRE_REALDATA(kMoore);
  const std::string map = Replace(MooreMapText(), "mass_kg = 79.4", "");
  ImportReport r;
  const Session s = ImportMoore(map, &r);
  ASSERT_TRUE(Assumed(s, "subject.mass_kg"));
  ASSERT_FALSE(r.assumed.empty());
  EXPECT_NE(r.Summary().find("assumed: subject.mass_kg"), std::string::npos) << r.Summary();
  // session.toml keeps it: a reader of the results can tell.
  const auto dir = std::filesystem::temp_directory_path() / "ankletune_import_usability_mass";
  std::filesystem::remove_all(dir);
  WriteSession(dir, s);
  EXPECT_TRUE(Assumed(ReadSession(dir), "subject.mass_kg"));
  std::filesystem::remove_all(dir);

  ImportOptions o;
  o.mass_kg = 79.4;
  ImportReport r2;
  const Session s2 = ImportMoore(map, &r2, o);
  EXPECT_EQ(s2.meta.subject.mass_kg, 79.4);
  EXPECT_FALSE(Assumed(s2, "subject.mass_kg"));
}

// The map chooses Hof's treadmill XcoM_AP for the lab's treadmill (top-level
// mos_ap); it reaches session.toml, which analyze reads. A bad value names
// the map's line and key.
TEST(ImportUsability, MapChoosesTheTreadmillMosApForm) {
  ANKLETUNE_REQUIRE_REALDATA(kMoore);
  ImportReport r;
  EXPECT_EQ(ImportMoore(MooreMapText(), &r).meta.mos_ap, "paper");
  const Session s = ImportMoore("mos_ap = \"treadmill\"\n" + MooreMapText(), &r);
  EXPECT_EQ(s.meta.mos_ap, "treadmill");
  const auto dir = std::filesystem::temp_directory_path() / "ankletune_import_usability_mos_ap";
  std::filesystem::remove_all(dir);
  WriteSession(dir, s);
  EXPECT_EQ(ReadSession(dir).meta.mos_ap, "treadmill");
  std::filesystem::remove_all(dir);
  try {
    ParseImportMap("mos_ap = \"hof\"\n", "m.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("m.toml:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mos_ap: 'hof', expected 'paper'"), std::string::npos) << e.what();
  }
}

TEST(ImportUsability, TimeStampGapsReportedWithTheirLengths) {
  ANKLETUNE_REQUIRE_REALDATA(kMoore);
  ImportReport r;
  ImportMoore(MooreMapText(), &r);
  // Independently: steps of the file's own time column longer than 15 ms.
  const CsvTable t = ReadCsv(kMoore);
  const auto& time = t.Column("time");
  size_t gaps = 0;
  double longest = 0.0;
  for (size_t i = 0; i + 1 < time.size(); ++i) {
    const double dt = time[i + 1] - time[i];
    if (dt > 0.015) {
      ++gaps;
      longest = std::max(longest, dt);
    }
  }
  EXPECT_EQ(gaps, 15u);
  EXPECT_EQ(r.time_gaps, gaps);
  EXPECT_NEAR(r.longest_time_gap_s, longest, 1e-9);
  EXPECT_NEAR(longest, 0.137, 0.001);
}

TEST(ImportUsability, UnitMistakesAreRefusedWithTheLikelyCause) {
  ANKLETUNE_REQUIRE_REALDATA(kMoore);
  ImportReport r;
  // Seconds declared ms: 100 kHz.
  try {
    ImportMoore(Replace(MooreMapText(), "time_unit = \"s\"", "time_unit = \"ms\""), &r);
    FAIL() << "a 100 kHz marker rate was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sampling rate"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("time_unit"), std::string::npos) << e.what();
  }
  // Metres declared mm: the pelvis 1 mm above the heels.
  std::string mm = MooreMapText();
  for (int k = 0; k < 5; ++k) mm = Replace(mm, "unit = \"m\"\n\n[markers", "unit = \"mm\"\n\n[markers");
  mm = Replace(mm, "unit = \"m\"\n\n# The table's", "unit = \"mm\"\n\n# The table's");
  try {
    ImportMoore(mm, &r);
    FAIL() << "markers in m declared mm were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("declared unit = \"mm\""), std::string::npos) << e.what();
  }
}

// A force mat: vertical force and a 2-D CoP per foot, no force_x/y.
TEST(ImportUsability, VerticalForceAndCopAloneAreAForceMat) {
  const auto dir = std::filesystem::temp_directory_path() / "ankletune_import_forcemat";
  std::filesystem::create_directories(dir);
  std::ofstream csv(dir / "mat.csv");
  csv << "t,LASI_x,LASI_y,LASI_z,LHEE_x,LHEE_y,LHEE_z,LTOE_x,LTOE_y,LTOE_z,cop_x,cop_y,fz\n";
  for (int i = 0; i < 200; ++i) {
    const double t = i / 100.0, y = 1.2 * t;
    const double fz = i >= 50 && i < 120 ? 600.0 : 0.0;
    csv << t << ",0.1," << y << ",1.0,0.1," << y - 0.1 << ",0.05,0.1," << y + 0.1 << ",0.05,"
        << (fz > 0 ? "0.1," : ",") << (fz > 0 ? std::to_string(y) : "") << "," << fz << "\n";
  }
  csv.close();
  const std::string map =
      "format = \"csv\"\n[subject]\nmass_kg = 70\nleg_length_m = 0.9\nprosthetic_side = \"left\"\n"
      "[axes]\nml = \"+x\"\nap = \"+y\"\nvt = \"+z\"\n[csv]\ntime_column = \"t\"\n"
      "[markers.LASI]\nx = \"LASI_x\"\ny = \"LASI_y\"\nz = \"LASI_z\"\nunit = \"m\"\n"
      "[markers.LHEE]\nx = \"LHEE_x\"\ny = \"LHEE_y\"\nz = \"LHEE_z\"\nunit = \"m\"\n"
      "[markers.LTOE]\nx = \"LTOE_x\"\ny = \"LTOE_y\"\nz = \"LTOE_z\"\nunit = \"m\"\n"
      "[cop.left]\nx = \"cop_x\"\ny = \"cop_y\"\nunit = \"m\"\nforce_vertical = \"fz\"\n"
      "[events]\nsource = \"detect\"\n";
  ImportReport r;
  const Session s = ImportCsvTable(ReadCsv(dir / "mat.csv"), ParseImportMap(map, "mat.toml"), dir, &r);
  ASSERT_EQ(s.cop.size(), 200u);
  EXPECT_EQ(s.cop.left.force_vt_n[60], 600.0);
  EXPECT_EQ(s.cop.left.force_vt_n[10], 0.0);
  EXPECT_NEAR(s.cop.left.cop_ap_m[60], 1.2 * 0.6, 1e-9);
  EXPECT_TRUE(std::isnan(s.cop.left.cop_ap_m[10]));
  EXPECT_NEAR(s.meta.speed_m_per_s, 1.2, 1e-6);  // the CSV path estimates speed too
  std::filesystem::remove_all(dir);
}

TEST(ImportUsability, NexusSubjectPrefixIsStripped) {
  c3d::File f;
  f.point_labels = {"Pat01:LASI", "Pat01:RASI", "LHEE"};
  EXPECT_EQ(f.PointIndex("LASI"), 0);
  EXPECT_EQ(f.PointIndex("RASI"), 1);
  EXPECT_EQ(f.PointIndex("LHEE"), 2);
  f.point_labels.push_back("Pat02:LASI");
  EXPECT_EQ(f.PointIndex("LASI"), -1);  // two subjects: name it in full
  EXPECT_EQ(f.PointIndex("Pat02:LASI"), 3);
}

}  // namespace
}  // namespace ankletune::datasets
