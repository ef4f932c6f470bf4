#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "datasets/input_error.h"
#include "datasets/session_io.h"
#include "tests/datasets/dataset_test_util.h"

namespace ankletune::datasets {
namespace {

constexpr double kTolerance = 1e-9;
constexpr double kPi = 3.14159265358979323846;

const char* const kValid = R"(speed_m_per_s = 0.65
source = "recorded"
notes = "S3, AC, compliant"

[subject]
id = "S3"
mass_kg = 71.5
leg_length_m = 0.93
prosthetic_side = "right"

[controller]
kind = "admittance"
k_d_nm_per_deg = 15
feedback_gain_k = 0.45
b_d_nms_per_deg = 0.0

[terrain]
left = 63.0
right = "rigid"

[rates]
prosthesis_hz = 100
markers_hz = 100.0
cop_hz = 65

[markers]
LASI = "LASIS"
RHEE = "R_HEEL"
)";

std::string Edit(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

TEST(SessionMetaTest, ParsesAndConvertsToSI) {
  const SessionMeta m = ParseSessionMeta(kValid, "session.toml");
  EXPECT_EQ(m.subject.id, "S3");
  EXPECT_NEAR(m.subject.mass_kg, 71.5, kTolerance);
  EXPECT_NEAR(m.subject.leg_length_m, 0.93, kTolerance);
  EXPECT_EQ(m.subject.prosthetic_side, Side::kRight);
  EXPECT_EQ(m.controller.kind, ControllerKind::kAdmittance);
  // 15 N·m/deg = 15 · 180/π N·m/rad.
  EXPECT_NEAR(m.controller.k_d_nm_per_rad, 15.0 * 180.0 / kPi, kTolerance);
  EXPECT_NEAR(m.controller.feedback_gain_k, 0.45, kTolerance);
  EXPECT_NEAR(m.terrain.k_left_n_per_m, 63000.0, kTolerance);
  EXPECT_TRUE(std::isinf(m.terrain.k_right_n_per_m));
  EXPECT_NEAR(m.speed_m_per_s, 0.65, kTolerance);
  EXPECT_NEAR(m.cop_rate_hz, 65.0, kTolerance);
  EXPECT_EQ(m.marker_map.at("LASI"), "LASIS");
  EXPECT_EQ(m.marker_map.at("RHEE"), "R_HEEL");
  EXPECT_EQ(m.source, "recorded");
  EXPECT_EQ(m.notes, "S3, AC, compliant");
}

TEST(SessionMetaTest, FormatThenParseIsTheSameMeta) {
  SessionMeta m = ParseSessionMeta(kValid, "a.toml");
  m.marker_map["weird key"] = "x\"y";
  m.notes = "line1\nline2";
  const SessionMeta back = ParseSessionMeta(FormatSessionMeta(m), "b.toml");
  EXPECT_EQ(back.subject.id, m.subject.id);
  EXPECT_NEAR(back.subject.mass_kg, m.subject.mass_kg, kTolerance);
  EXPECT_NEAR(back.controller.k_d_nm_per_rad, m.controller.k_d_nm_per_rad, kTolerance);
  EXPECT_NEAR(back.controller.b_d_nms_per_rad, m.controller.b_d_nms_per_rad, kTolerance);
  EXPECT_NEAR(back.terrain.k_left_n_per_m, m.terrain.k_left_n_per_m, kTolerance);
  EXPECT_TRUE(std::isinf(back.terrain.k_right_n_per_m));
  EXPECT_EQ(back.marker_map, m.marker_map);
  EXPECT_EQ(back.notes, m.notes);
  EXPECT_EQ(back.subject.prosthetic_side, m.subject.prosthetic_side);
  EXPECT_EQ(back.controller.kind, m.controller.kind);
}

// The XcoM_AP form of the margins (gait/com.h): absent = "paper", and
// written only when it is not.
TEST(SessionMetaTest, MosApFormRoundTripsAndIsChecked) {
  SessionMeta m = ParseSessionMeta(kValid, "a.toml");
  EXPECT_EQ(m.mos_ap, "paper");
  EXPECT_EQ(FormatSessionMeta(m).find("mos_ap"), std::string::npos);
  m.mos_ap = "treadmill";
  EXPECT_EQ(ParseSessionMeta(FormatSessionMeta(m), "b.toml").mos_ap, "treadmill");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("source =", "mos_ap = \"hof\"\nsource ="), "s.toml"),
                     "mos_ap: \"hof\", expected one of \"paper\", \"treadmill\"");
}

TEST(SessionMetaTest, UnknownKeyIsAnErrorNamingIt) {
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("mass_kg = 71.5", "mass_kg = 71.5\nmass = 3"), "s.toml"),
                     "s.toml:8:1: unknown key [subject] mass", "known: id, mass_kg");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("source =", "sorce = 1\nsource ="), "s.toml"),
                     "s.toml:2:1: unknown key sorce");
}

TEST(SessionMetaTest, OutOfRangeValueNamesFieldValueAndRange) {
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("mass_kg = 71.5", "mass_kg = -3"), "s.toml"),
                     "s.toml:7:11: [subject] mass_kg: -3, expected a number in 10..300 kg");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("left = 63.0", "left = 0"), "s.toml"),
                     "[terrain] left: 0, expected \"rigid\" or a stiffness in kN/m");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("k_d_nm_per_deg = 15", "k_d_nm_per_deg = 0"), "s.toml"),
                     "[controller] k_d_nm_per_deg: 0, expected a number in 0.1..200");
}

TEST(SessionMetaTest, WrongTypeOrChoice) {
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("markers_hz = 100.0", "markers_hz = \"100\""), "s.toml"),
                     "[rates] markers_hz: \"100\", expected a number");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("\"right\"", "\"both\""), "s.toml"),
                     "[subject] prosthetic_side: \"both\", expected one of \"left\", \"right\"");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("right = \"rigid\"", "right = \"soft\""), "s.toml"),
                     "[terrain] right: \"soft\"");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("RHEE = \"R_HEEL\"", "RHEE = 4"), "s.toml"),
                     "[markers] RHEE: 4, expected the marker's name");
}

TEST(SessionMetaTest, MissingTableOrKey) {
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("[rates]", "[ratez]"), "s.toml"),
                     "s.toml: missing table [rates]");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("cop_hz = 65", ""), "s.toml"),
                     "missing [rates] cop_hz");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("k_d_nm_per_deg = 15", ""), "s.toml"),
                     "missing [controller] k_d_nm_per_deg");
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("speed_m_per_s = 0.65", ""), "s.toml"),
                     "missing speed_m_per_s");
}

TEST(SessionMetaTest, SpeedMayBeInTheTerrainTableButNotTwice) {
  const std::string moved =
      Edit("speed_m_per_s = 0.65\n", "");
  std::string in_terrain = moved;
  in_terrain.replace(in_terrain.find("right = \"rigid\""), 15, "right = \"rigid\"\nspeed_m_per_s = 1.1");
  EXPECT_NEAR(ParseSessionMeta(in_terrain, "s.toml").speed_m_per_s, 1.1, kTolerance);
  std::string twice = kValid;
  twice.replace(twice.find("right = \"rigid\""), 15, "right = \"rigid\"\nspeed_m_per_s = 1.1");
  EXPECT_INPUT_ERROR(ParseSessionMeta(twice, "s.toml"), "speed_m_per_s given both");
}

TEST(SessionMetaTest, SyntaxErrorHasLineAndColumn) {
  EXPECT_INPUT_ERROR(ParseSessionMeta(Edit("id = \"S3\"", "id = \"S3"), "s.toml"), "s.toml:6:");
}

}  // namespace
}  // namespace ankletune::datasets
