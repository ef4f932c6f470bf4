#include "reports/tables.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace ankletune::reports {
namespace {

TEST(MarkedCell, BoldWhenImprovedAsteriskWhenPBelowAlpha) {
  EXPECT_EQ(MarkedCell(0.5, true, 0.004), "**0.500***");
  EXPECT_EQ(MarkedCell(0.5, false, 0.004), "0.500*");
  EXPECT_EQ(MarkedCell(0.5, true, 0.02), "**0.500**");
  EXPECT_EQ(MarkedCell(0.5, false, 0.02), "0.500");
  // p = alpha is not below alpha.
  EXPECT_EQ(MarkedCell(1.25, false, 0.01), "1.250");
  EXPECT_EQ(MarkedCell(1.25, false, std::numeric_limits<double>::quiet_NaN()), "1.250");
  EXPECT_EQ(MarkedCell(12.345, false, 0.001, 0.01, 1), "12.3*");
  EXPECT_EQ(MarkedCell(std::numeric_limits<double>::quiet_NaN(), true, 0.001), "–");
  // Rounding to zero drops the sign.
  EXPECT_EQ(MarkedCell(-0.0003, true, 0.5), "**0.000**");
  EXPECT_EQ(MarkedCell(-0.0006, false, 0.5), "-0.001");
  EXPECT_EQ(MarkedCell(-0.04, false, 0.5, 0.01, 1), "0.0");
  // A looser alpha turns the asterisk on.
  EXPECT_EQ(MarkedCell(0.5, false, 0.03, 0.05), "0.500*");
}

TEST(MarkdownTable, LayoutMatchesHandWrittenTable) {
  Table t{"", {"Subject", "λS ML"}, {{"S1", "**0.100**"}, {"Average", "0.2"}}};
  const std::string expected =
      "| Subject | λS ML     |\n"
      "|---------|-----------|\n"
      "| S1      | **0.100** |\n"
      "| Average | 0.2       |\n";
  EXPECT_EQ(MarkdownTable(t), expected);
}

TEST(HtmlTable, BoldBecomesBTag) {
  Table t{"T", {"a"}, {{"**1.0***"}}};
  EXPECT_EQ(HtmlTable(t), "<table class=\"paper\"><caption>T</caption><thead><tr><th>a</th></tr></thead>"
                          "<tbody><tr><td><b>1.0</b>*</td></tr></tbody></table>\n");
}

TEST(ComparisonTables, RowsPerTrialAndAverageWithMarks) {
  const nlohmann::json c = nlohmann::json::parse(R"({
    "trials": [
      {"subject": "S1", "terrain": "rigid", "controller": "TC", "is_baseline": true,
       "lyapunov": {"ml": {"lambda_s": {"mean": 0.5}, "lambda_l": {"mean": 0.05}}},
       "mos": {"left": {"ml_mm": {"mean": 40.0, "p": null, "improved": false}}}},
      {"subject": "S1", "terrain": "rigid", "controller": "AC 15 Nm/deg", "is_baseline": false,
       "lyapunov": {"ml": {"lambda_s": {"mean": 0.4}, "lambda_l": {"mean": 0.06},
                           "improved_s": true, "improved_l": false}},
       "mos": {"left": {"ml_mm": {"mean": 45.04, "p": 0.002, "improved": true},
                        "ap_mm": {"mean": 90.0, "p": 0.2, "improved": false}}}}],
    "averages": [
      {"terrain": "rigid", "controller": "AC 15 Nm/deg",
       "lyapunov": {"ml": {"lambda_s": {"mean": 0.4}, "improved_s": true}},
       "mos": {"left": {"ml_mm": {"mean": 45.0, "p": 0.5, "improved": true}}}}]})");
  const auto tables = ComparisonTables(c);
  ASSERT_EQ(tables.size(), 2u);
  const Table& lam = tables[0];
  ASSERT_EQ(lam.rows.size(), 3u);
  EXPECT_EQ(lam.rows[0], (std::vector<std::string>{"S1", "TC", "0.500", "0.050", "–", "–", "–", "–"}));
  EXPECT_EQ(lam.rows[1], (std::vector<std::string>{"S1", "AC 15 Nm/deg", "**0.400**", "0.060", "–", "–", "–", "–"}));
  EXPECT_EQ(lam.rows[2][0], "Average");
  EXPECT_EQ(lam.rows[2][2], "**0.400**");
  const Table& mos = tables[1];
  ASSERT_EQ(mos.rows.size(), 3u);
  EXPECT_EQ(mos.rows[0], (std::vector<std::string>{"S1", "TC", "40.0", "–", "–", "–"}));
  EXPECT_EQ(mos.rows[1], (std::vector<std::string>{"S1", "AC 15 Nm/deg", "**45.0***", "90.0", "–", "–"}));
  EXPECT_EQ(mos.rows[2], (std::vector<std::string>{"Average", "AC 15 Nm/deg", "**45.0**", "–", "–", "–"}));
}


TEST(ComparisonTables, LambdaAsteriskFromPValueOrSignificantFlag) {
  // λ_S ML: p_s = 0.004 < 0.01 (asterisk); λ_L ML: p_l = 0.02 (none at 0.01,
  // one at 0.05); AP: no p, significant_s true / significant_l false; VT:
  // p_s = 0.01 is not below alpha.
  const nlohmann::json c = nlohmann::json::parse(R"({
    "trials": [
      {"subject": "S1", "terrain": "rigid", "controller": "AC 15 Nm/deg", "is_baseline": false,
       "lyapunov": {
         "ml": {"lambda_s": {"mean": 0.4}, "lambda_l": {"mean": 0.06}, "improved_s": true, "improved_l": false,
                "p_s": 0.004, "p_l": 0.02, "significant_s": true, "significant_l": false},
         "ap": {"lambda_s": {"mean": 0.5}, "lambda_l": {"mean": 0.07}, "significant_s": true, "significant_l": false},
         "vt": {"lambda_s": {"mean": 0.6}, "lambda_l": {"mean": 0.08}, "p_s": 0.01, "p_l": null,
                "significant_s": false, "significant_l": false}}}]})");
  const auto strict = ComparisonTables(c, 0.01);
  ASSERT_EQ(strict.size(), 2u);
  ASSERT_EQ(strict[0].rows.size(), 1u);
  EXPECT_EQ(strict[0].rows[0], (std::vector<std::string>{"S1", "AC 15 Nm/deg", "**0.400***", "0.060", "0.500*", "0.070", "0.600", "0.080"}));
  const auto loose = ComparisonTables(c, 0.05);
  EXPECT_EQ(loose[0].rows[0][3], "0.060*");
  EXPECT_EQ(loose[0].rows[0][6], "0.600*");
  EXPECT_NE(strict[0].title.find("* = p < 0.01"), std::string::npos) << strict[0].title;
}

}  // namespace
}  // namespace ankletune::reports
