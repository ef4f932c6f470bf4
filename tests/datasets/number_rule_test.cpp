// The finite-number rule (issue 20): ranges by unit suffix, compact numbers,
// and the CSV and JSON readers applying it with file:line:column.
#include "datasets/number_rule.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "datasets/csv_table.h"
#include "datasets/input_error.h"
#include "datasets/json_text.h"

namespace ankletune::datasets {
namespace {

template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(NumberRule, RangeComesFromTheUnitSuffixLongestFirst) {
  EXPECT_EQ(PlausibleRangeOf("tibia_gyro_deg_per_s")->unit, "deg/s");
  EXPECT_EQ(PlausibleRangeOf("ankle_angle_deg")->unit, "deg");
  EXPECT_EQ(PlausibleRangeOf("k_d_nm_per_deg")->unit, "N·m/deg");
  EXPECT_EQ(PlausibleRangeOf("LASI_x_mm")->max, 1e6);
  EXPECT_EQ(PlausibleRangeOf("moment_nm")->max, 1e4);
  EXPECT_EQ(PlausibleRangeOf("left_force_vt_n")->unit, "N");
  EXPECT_EQ(PlausibleRangeOf("speed_m_per_s")->unit, "m/s");
  // A rate the table does not know is not taken for its last unit.
  EXPECT_FALSE(PlausibleRangeOf("k_ground_n_per_m").has_value());
  EXPECT_FALSE(PlausibleRangeOf("noise_sd").has_value());
}

TEST(NumberRule, CompactNumbersAndProblems) {
  EXPECT_EQ(CompactNumber(-1e300), "-1e+300");
  EXPECT_EQ(CompactNumber(5.0), "5");
  EXPECT_EQ(CompactNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(NumberProblem(std::nan(""), std::nullopt), "is not finite");
  EXPECT_EQ(NumberProblem(1e5, PlausibleRangeOf("ankle_angle_deg")),
            "is outside the plausible range -720..720 deg");
  EXPECT_EQ(NumberProblem(719.0, PlausibleRangeOf("ankle_angle_deg")), "");
  EXPECT_EQ(ErrorOf([] { RequireNumber(1e300, "1" + std::string(300, '0'), "f:3:2", "column 'moment_nm'",
                                       PlausibleRangeOf("moment_nm")); }),
            "f:3:2: column 'moment_nm': 100000000000... (1e+300) is outside the plausible range "
            "-10000..10000 N·m");
}

TEST(NumberRule, CsvCellsAreCheckedWithLineAndColumn) {
  const std::string head = "time_s,moment_nm,free\n0,1,1\n";
  EXPECT_EQ(ErrorOf([&] { ParseCsv(head + "1,inf,2\n", "s.csv"); }),
            "s.csv:3:2: column 'moment_nm': inf is not finite");
  EXPECT_EQ(ErrorOf([&] { ParseCsv(head + "1,2,-inf\n", "s.csv"); }),
            "s.csv:3:3: column 'free': -inf is not finite");
  EXPECT_EQ(ErrorOf([&] { ParseCsv(head + "1,1e999,2\n", "s.csv"); }),
            "s.csv:3:2: column 'moment_nm': 1e999 is not finite");
  EXPECT_NE(ErrorOf([&] { ParseCsv(head + "1,-2e4,2\n", "s.csv"); })
                .find("s.csv:3:2: column 'moment_nm': -2e4 is outside the plausible range"),
            std::string::npos);
  // Documented gaps stay NaN; a column without a unit suffix takes any finite value.
  const CsvTable t = ParseCsv(head + "1,,1e300\n", "s.csv");
  EXPECT_TRUE(std::isnan(t.Column("moment_nm")[1]));
  EXPECT_EQ(t.Column("free")[1], 1e300);
}

TEST(NumberRule, JsonOverflowNamesLineColumnAndKey) {
  EXPECT_EQ(ErrorOf([] { ParseJsonText("{\n  \"a\": 1,\n  \"k_d_nm_per_deg\": 1e999\n}", "p.json"); }),
            "p.json:3:21: key 'k_d_nm_per_deg': 1e999 is not finite");
  EXPECT_NE(ErrorOf([] { ParseJsonText("{\n  \"a\": ,\n}", "p.json"); }).find("p.json:2:8: not valid JSON"),
            std::string::npos);
  EXPECT_EQ(ParseJsonText("{\"a\": [1, 2.5]}", "p.json")["a"][1].get<double>(), 2.5);
}

}  // namespace
}  // namespace ankletune::datasets
