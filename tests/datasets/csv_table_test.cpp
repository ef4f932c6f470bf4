#include "datasets/csv_table.h"

#include <gtest/gtest.h>

#include <cmath>

#include "datasets/input_error.h"
#include "datasets/session.h"
#include "tests/datasets/dataset_test_util.h"

namespace ankletune::datasets {
namespace {

using testing::ScratchDir;
using testing::WriteText;

constexpr double kExact = 0.0;

TEST(CsvTableTest, ParsesNumbersEmptyCellsCommentsAndLineNumbers) {
  const std::string text =
      "# exported by hand\n"
      "time_s,a_mm, b \n"
      "0.0,1.5,-2e-3\n"
      "\n"
      "# a comment between rows\n"
      "0.01,,+7\r\n"
      "0.02,nan,  3.25  \n";
  const CsvTable t = ParseCsv(text, "x.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"time_s", "a_mm", "b"}));
  EXPECT_EQ(t.header_line, 2u);
  ASSERT_EQ(t.rows(), 3u);
  EXPECT_EQ(t.line_of_row, (std::vector<size_t>{3, 6, 7}));
  EXPECT_NEAR(t.Column("time_s")[1], 0.01, kExact);
  EXPECT_NEAR(t.Column("a_mm")[0], 1.5, kExact);
  EXPECT_TRUE(std::isnan(t.Column("a_mm")[1]));
  EXPECT_TRUE(std::isnan(t.Column("a_mm")[2]));
  EXPECT_NEAR(t.Column("b")[0], -0.002, kExact);
  EXPECT_NEAR(t.Column("b")[1], 7.0, kExact);
  EXPECT_NEAR(t.Column("b")[2], 3.25, kExact);
  EXPECT_EQ(t.ColumnIndex("b"), 2);
  EXPECT_EQ(t.ColumnIndex("c"), -1);
  EXPECT_EQ(t.Where(1), "x.csv:6");
}

TEST(CsvTableTest, NonNumericCellNamesFileLineAndColumn) {
  EXPECT_INPUT_ERROR(ParseCsv("t,ankle_angle_deg\n0,1\n0.1,abc\n", "p.csv"),
                     "p.csv:3: column 'ankle_angle_deg': 'abc' is not a number");
  EXPECT_INPUT_ERROR(ParseCsv("t\n1.5x\n", "p.csv"), "p.csv:2", "'1.5x' is not a number");
}

TEST(CsvTableTest, MissingColumnListsTheColumnsThereAre) {
  const CsvTable t = ParseCsv("a,b\n1,2\n", "m.csv");
  EXPECT_INPUT_ERROR(t.Column("time_s"), "m.csv: missing column 'time_s' (have: a, b)");
}

TEST(CsvTableTest, WrongCellCountDuplicatedAndEmptyHeaderNames) {
  EXPECT_INPUT_ERROR(ParseCsv("a,b\n1,2\n1,2,3\n", "w.csv"), "w.csv:3: 3 cells, expected 2");
  EXPECT_INPUT_ERROR(ParseCsv("a,b\n1\n", "w.csv"), "w.csv:2: 1 cells, expected 2");
  EXPECT_INPUT_ERROR(ParseCsv("a,b,a\n1,2,3\n", "d.csv"), "d.csv:1: duplicated column 'a'");
  EXPECT_INPUT_ERROR(ParseCsv("a,,b\n1,2,3\n", "e.csv"), "e.csv:1: column 2 has an empty name");
  EXPECT_INPUT_ERROR(ParseCsv("# only a comment\n", "z.csv"), "z.csv: empty file");
}

TEST(CsvTableTest, TrailingDelimiterIsTolerated) {
  const CsvTable t = ParseCsv("a,b,\n1,2,\n3,4\n", "t.csv");
  ASSERT_EQ(t.header.size(), 2u);
  ASSERT_EQ(t.rows(), 2u);
  EXPECT_NEAR(t.Column("b")[1], 4.0, kExact);
}

TEST(CsvTableTest, EmptyCellsRejectedWhereValuesAreRequired) {
  CsvReadOptions strict_time;
  strict_time.columns_requiring_values = {"time_s"};
  EXPECT_INPUT_ERROR(ParseCsv("time_s,x\n0,1\n,2\n", "r.csv", strict_time),
                     "r.csv:3: column 'time_s': empty cell, expected a number");
  EXPECT_NO_THROW(ParseCsv("time_s,x\n0,1\n1,\n", "r.csv", strict_time));
  CsvReadOptions strict_all;
  strict_all.allow_empty_cells = false;
  EXPECT_INPUT_ERROR(ParseCsv("time_s,x\n0,1\n1,\n", "r.csv", strict_all),
                     "r.csv:3: column 'x': empty cell");
}

TEST(CsvTableTest, TextAndQuotedColumns) {
  CsvReadOptions opt;
  opt.text_columns = {"side", "note"};
  const CsvTable t = ParseCsv("time_s,side,\"note\"\n1.0,left,\"2,5\"\n", "e.csv", opt);
  ASSERT_EQ(t.header, (std::vector<std::string>{"time_s", "side", "note"}));
  EXPECT_EQ(t.TextColumn("side"), std::vector<std::string>{"left"});
  EXPECT_TRUE(std::isnan(t.Column("side")[0]));
  EXPECT_EQ(t.TextColumn("note"), std::vector<std::string>{"2,5"});
  // "2,5" is one quoted cell, and it is not a number.
  EXPECT_INPUT_ERROR(ParseCsv("a,b\n\"1,5\",2\n", "q.csv"), "q.csv:2: column 'a': '\"1,5\"'");
  EXPECT_INPUT_ERROR(t.TextColumn("time_s"), "missing column 'time_s'");
}

TEST(CsvTableTest, SkipLinesAndByteOrderMark) {
  CsvReadOptions opt;
  opt.skip_lines = 2;
  const CsvTable t = ParseCsv("\xEF\xBB\xBFpreamble\nmore\nx\n5\n", "s.csv", opt);
  ASSERT_EQ(t.header, std::vector<std::string>{"x"});
  EXPECT_EQ(t.line_of_row[0], 4u);
  const CsvTable b = ParseCsv("\xEF\xBB\xBFx\n5\n", "s.csv");
  EXPECT_EQ(b.header, std::vector<std::string>{"x"});
}

TEST(CsvTableTest, ReadCsvFromDiskAndMissingFile) {
  ScratchDir dir;
  WriteText(dir.path() / "a.csv", "x,y\n1,2\n3,4\n");
  const CsvTable t = ReadCsv(dir.path() / "a.csv");
  EXPECT_NEAR(t.Column("y")[1], 4.0, kExact);
  EXPECT_INPUT_ERROR(ReadCsv(dir.path() / "nope.csv"), "nope.csv: missing file");
}

TEST(CsvWriterTest, FixedDecimalsEmptyCellForNaNAndTextColumns) {
  CsvWriter w;
  w.Add("t", {0.0, 0.015384615}, 6).Add("v", {1.23456, kNaN}, 2).AddText("s", {"a", "b"});
  EXPECT_EQ(w.Format(), "t,v,s\n0.000000,1.23,a\n0.015385,,b\n");
  CsvWriter bad;
  bad.Add("a", {1.0}).Add("b", {1.0, 2.0});
  EXPECT_THROW(bad.Format(), std::invalid_argument);
  EXPECT_EQ(FormatCsv({"a"}, {{-0.5, 2.0}}, 1), "a\n-0.5\n2.0\n");
}

TEST(CsvWriterTest, RoundTripWithinHalfTheLastDecimal) {
  constexpr int kDecimals = 4;
  const double kTolerance = 0.5 * std::pow(10.0, -kDecimals) + 1e-12;
  std::vector<double> v;
  for (int i = 0; i < 200; ++i) v.push_back(std::sin(0.37 * i) * 123.456789 + 1e-3 * i);
  v[17] = kNaN;
  const CsvTable t = ParseCsv(FormatCsv({"v"}, {v}, kDecimals), "rt.csv");
  ASSERT_EQ(t.rows(), v.size());
  for (size_t i = 0; i < v.size(); ++i) {
    if (std::isnan(v[i])) {
      EXPECT_TRUE(std::isnan(t.Column("v")[i]));
    } else {
      EXPECT_NEAR(t.Column("v")[i], v[i], kTolerance) << i;
    }
  }
}

}  // namespace
}  // namespace ankletune::datasets
