// Tests of datasets/column_map: a full map parses to the right units and
// signs; every kind of mistake is an InputError naming file:line:col and key.
#include "datasets/column_map.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "datasets/input_error.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

constexpr double kTolerance = 1e-12;

std::string ErrorOf(const std::string& toml) {
  try {
    ParseImportMap(toml, "map.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(ImportMap, ParsesAFullCsvMap) {
  const ImportMap m = ParseImportMap(R"(
format = "csv"
speed_m_per_s = 1.1
[subject]
id = "S7"
mass_kg = 62.5
leg_length_m = 0.88
prosthetic_side = "right"
[axes]
ml = "+z"
ap = "+x"
vt = "+y"
[markers.LHEE]
name = "LeftFoot"
x = "lx"
y = "ly"
z = "lz"
unit = "mm"
[cop.right]
x = "cx"
y = "cy"
z = "cz"
unit = "m"
force_x = "fx"
force_y = "fy"
force_z = "fz"
[csv]
time_column = "t"
time_unit = "ms"
[prosthesis.right]
ankle_angle = { column = "a", unit = "deg", sign = "plantarflexion_positive", offset = 90 }
ankle_moment = { column = "m", unit = "Nmm", sign = "dorsiflexion_positive" }
[plates]
min_vertical_force_n = 30
feet = ["left", "auto", "none"]
[events]
source = "csv"
file = "ev.csv"
left_foot_strike = "lhs"
right_toe_off = "rto"
)",
                                     "full.toml");
  EXPECT_EQ(m.format, RecordingFormat::kCsv);
  ASSERT_TRUE(m.speed_m_per_s.has_value());
  EXPECT_DOUBLE_EQ(*m.speed_m_per_s, 1.1);
  EXPECT_EQ(m.subject.id, "S7");
  EXPECT_DOUBLE_EQ(m.subject.mass_kg, 62.5);
  EXPECT_EQ(m.subject.prosthetic_side, Side::kRight);
  ASSERT_TRUE(m.axes.has_value());
  EXPECT_EQ(m.axes->ToString(), "ml=+z ap=+x vt=+y");
  const auto& lhee = m.csv_markers.at("LHEE");
  EXPECT_EQ(lhee.name, "LeftFoot");
  EXPECT_EQ(lhee.lab_xyz[2], "lz");
  EXPECT_NEAR(lhee.to_m, 1e-3, kTolerance);
  EXPECT_TRUE(m.cop[1].present());
  EXPECT_FALSE(m.cop[0].present());
  EXPECT_EQ(m.cop[1].force_lab_xyz[1], "fy");
  EXPECT_EQ(m.time_column, "t");
  EXPECT_NEAR(m.time_to_s, 1e-3, kTolerance);
  ASSERT_TRUE(m.ankle[1].has_value());
  // 10 deg plantarflexion read as raw -80 (offset 90): dorsiflexion-positive
  // radians = -(−80 + 90) deg = −10 deg.
  EXPECT_NEAR(m.ankle[1]->angle.ToSi(-80.0), -units::DegToRad(10.0), kTolerance);
  // 2000 N·mm dorsiflexion moment = -2 N·m plantarflexion.
  EXPECT_NEAR(m.ankle[1]->moment.ToSi(2000.0), -2.0, kTolerance);
  EXPECT_DOUBLE_EQ(m.min_vertical_force_n, 30.0);
  ASSERT_EQ(m.plate_feet.size(), 3u);
  EXPECT_EQ(m.plate_feet[0], PlateFoot::kLeft);
  EXPECT_EQ(m.plate_feet[2], PlateFoot::kNone);
  EXPECT_EQ(m.events, EventSource::kCsv);
  EXPECT_EQ(m.events_file, "ev.csv");
  EXPECT_EQ(m.event_columns[0][0], "lhs");
  EXPECT_EQ(m.event_columns[1][1], "rto");
  EXPECT_TRUE(m.event_columns[0][1].empty());
}

TEST(ImportMap, C3dMarkerNamesAndDefaults) {
  const ImportMap m = ParseImportMap("[markers]\nLASI = \"LASIS\"\n", "c.toml");
  EXPECT_EQ(m.format, RecordingFormat::kAuto);
  EXPECT_EQ(m.marker_names.at("LASI"), "LASIS");
  EXPECT_FALSE(m.axes.has_value());
  EXPECT_EQ(m.events, EventSource::kRecorded);
  EXPECT_DOUBLE_EQ(m.min_vertical_force_n, 20.0);
}

TEST(ImportMap, ErrorsNameLineColumnAndKey) {
  std::string e = ErrorOf("[subject]\nmass_kg = 5\n");
  EXPECT_NE(e.find("map.toml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("subject.mass_kg"), std::string::npos) << e;
  EXPECT_NE(e.find("10..300"), std::string::npos) << e;

  e = ErrorOf("[subject]\nmas_kg = 60\n");
  EXPECT_NE(e.find("subject.mas_kg: unknown key"), std::string::npos) << e;

  e = ErrorOf("[markers]\nLKNE = \"x\"\n");
  EXPECT_NE(e.find("markers.LKNE"), std::string::npos) << e;

  e = ErrorOf("[axes]\nml = \"+x\"\nap = \"+y\"\nvt = \"-z\"\n");
  EXPECT_NE(e.find("right-handed"), std::string::npos) << e;

  e = ErrorOf("[axes]\nml = \"+x\"\nap = \"+x\"\nvt = \"+z\"\n");
  EXPECT_NE(e.find("once"), std::string::npos) << e;

  e = ErrorOf("[axes]\nml = \"x\"\nap = \"+y\"\nvt = \"+z\"\n");
  EXPECT_NE(e.find("axes.ml"), std::string::npos) << e;

  e = ErrorOf("[prosthesis.left]\nankle_angle = { column = \"a\", unit = \"grad\", sign = "
              "\"plantarflexion_positive\" }\nankle_moment = { column = \"m\", unit = \"N.m\", "
              "sign = \"plantarflexion_positive\" }\n");
  EXPECT_NE(e.find("prosthesis.left.ankle_angle.unit: 'grad'"), std::string::npos) << e;

  e = ErrorOf("[prosthesis.left]\nankle_angle = { column = \"a\", unit = \"rad\" }\n"
              "ankle_moment = { column = \"m\", unit = \"N.m\", sign = \"plantarflexion_positive\" }\n");
  EXPECT_NE(e.find("ankle_angle.sign: missing"), std::string::npos) << e;

  e = ErrorOf("[events]\nsource = \"csv\"\n");
  EXPECT_NE(e.find("events.file"), std::string::npos) << e;

  e = ErrorOf("[markers.LHEE]\nx = \"a\"\ny = \"b\"\nz = \"c\"\nunit = \"cm\"\n");
  EXPECT_NE(e.find("markers.LHEE.unit: 'cm'"), std::string::npos) << e;

  e = ErrorOf("[cop]\nmax_distance_to_foot_m = 3\n");
  EXPECT_NE(e.find("cop.max_distance_to_foot_m"), std::string::npos) << e;

  e = ErrorOf("format = \"c3d\"\n[plates\n");
  EXPECT_NE(e.find("map.toml:2:"), std::string::npos) << e;  // TOML syntax error
}

TEST(ImportMap, SignedAxes) {
  EXPECT_EQ(ParseSignedAxis("-y", "w").lab_axis, 1);
  EXPECT_DOUBLE_EQ(ParseSignedAxis("-y", "w").sign, -1.0);
  EXPECT_EQ(ParseSignedAxis("+Z", "w").lab_axis, 2);
  EXPECT_THROW(ParseSignedAxis("+w", "w"), InputError);
  AxisMap a;
  a.ml = {1, -1.0};
  a.ap = {0, 1.0};
  a.vt = {2, 1.0};  // (-y) × (+x) = +z
  EXPECT_TRUE(a.IsValid(nullptr));
  a.ml = {1, 1.0};
  EXPECT_FALSE(a.IsValid(nullptr));
}

TEST(ImportMap, ShippedExampleMapsParse) {
  const std::filesystem::path dir = std::filesystem::path(ANKLETUNE_SOURCE_DIR) / "datasets/example/maps";
  size_t n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(ReadImportMap(entry.path())) << entry.path();
    ++n;
  }
  EXPECT_GE(n, 3u);
}

}  // namespace
}  // namespace ankletune::datasets
