// CSV shape limits (issue 20): too many columns or too long a line is
// refused with its count before any cell is parsed, and a wide header that
// is allowed is indexed (a lookup per column no longer scans the header).
#include <gtest/gtest.h>

#include <string>

#include "datasets/csv_table.h"
#include "datasets/input_error.h"

namespace ankletune::datasets {
namespace {

std::string Header(size_t n) {
  std::string h;
  for (size_t i = 0; i < n; ++i) h += (i ? ",c" : "c") + std::to_string(i);
  return h;
}

TEST(CsvLimits, TooManyColumnsIsRefusedWithTheCount) {
  CsvReadOptions o;
  o.max_columns = 100;
  try {
    ParseCsv(Header(101) + "\n", "w.csv", o);
    FAIL() << "accepted 101 columns";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "w.csv:1: header of 101 columns, at most 100 allowed");
  }
  EXPECT_EQ(ParseCsv(Header(100) + "\n", "w.csv", o).header.size(), 100u);
}

TEST(CsvLimits, TooLongALineIsRefusedWithItsLength) {
  CsvReadOptions o;
  o.max_line_bytes = 64;
  try {
    ParseCsv("a,b\n1," + std::string(70, '2') + "\n", "l.csv", o);
    FAIL() << "accepted a 72-byte line";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "l.csv:2: line of 72 bytes, at most 64 allowed");
  }
}

TEST(CsvLimits, WideHeaderIsIndexedAndDuplicatesNamed) {
  const CsvTable t = ParseCsv(Header(50000) + "\n", "w.csv");
  EXPECT_EQ(t.ColumnIndex("c0"), 0);
  EXPECT_EQ(t.ColumnIndex("c49999"), 49999);
  EXPECT_EQ(t.ColumnIndex("nope"), -1);
  try {
    ParseCsv(Header(3000) + ",c17\n", "d.csv");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "d.csv:1: duplicated column 'c17' (columns 18 and 3001)");
  }
}

}  // namespace
}  // namespace ankletune::datasets
