// A small, fast CSV reader and writer shared by every file format here.
//
// Numeric CSV with one header row: each column becomes a std::vector<double>
// (NaN for an empty cell). The whole file is read into memory once and cells
// are parsed with std::from_chars, so a 10-minute 100 Hz marker file
// (60 000 rows x 31 columns) reads in a few tens of milliseconds.
//
//   CsvReadOptions opt;
//   opt.columns_requiring_values = {"time_s"};
//   CsvTable t = ReadCsv("markers.csv", opt);
//   const std::vector<double>& time = t.Column("time_s");   // throws if absent
//   size_t line = t.line_of_row[i];                          // for messages
//
// Errors are InputError with the place, e.g.
//   "markers.csv:42: column 'LASI_x_mm': 'abc' is not a number".
//
//   CsvWriter w;
//   w.Add("time_s", time, 4).Add("ankle_angle_deg", angle_deg, 4);
//   WriteFileAtomic(path, w.Format());   // NaN -> empty cell
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace ankletune::datasets {

struct CsvReadOptions {
  char delimiter = ',';
  // Lines starting with this prefix (after skip_lines) are ignored, anywhere
  // in the file. Empty: no comments.
  std::string comment_prefix = "#";
  // Lines skipped before the header (a preamble in some exports).
  size_t skip_lines = 0;
  // Empty cells become NaN when allowed; otherwise they are an error naming
  // the line and column. columns_requiring_values makes single columns
  // strict while the rest stay lenient.
  bool allow_empty_cells = true;
  std::vector<std::string> columns_requiring_values;
  // Columns kept as text (e.g. events.csv "side"); their numeric column is
  // all NaN and their cells are in CsvTable::text.
  std::vector<std::string> text_columns;
  // Pathological shapes are refused before any cell is parsed: more header
  // columns than this, or a line longer than max_line_bytes.
  size_t max_columns = 65536;
  size_t max_line_bytes = size_t{16} << 20;
};

struct CsvTable {
  std::string path;                         // as given, for messages
  size_t header_line = 1;                   // 1-based line of the header
  std::vector<std::string> header;
  std::vector<std::vector<double>> columns;  // columns[c][row]; NaN for empty
  std::vector<size_t> line_of_row;           // 1-based file line of each row
  std::map<std::string, std::vector<std::string>> text;  // text_columns only
  std::unordered_map<std::string, size_t> index;  // header name -> column; ParseCsv fills it

  // -1 if absent.
  int ColumnIndex(const std::string& name) const;
  // Throws InputError "file: missing column 'x' (have: a, b, c)".
  const std::vector<double>& Column(const std::string& name) const;
  const std::vector<std::string>& TextColumn(const std::string& name) const;
  size_t rows() const { return line_of_row.size(); }
  // "file:line" of a data row, for messages.
  std::string Where(size_t row) const;
};

// Reads a whole CSV file, in time linear in its size. Throws InputError for
// an unreadable file, an empty or duplicated header name, too many columns or
// too long a line, a row with a different number of cells than the header, a
// non-numeric cell, an empty cell where not allowed, or a number that breaks
// datasets/number_rule.h (infinite; outside the plausible range of the unit
// its column name ends in) — each naming file:line:column.
CsvTable ReadCsv(const std::filesystem::path& path, const CsvReadOptions& options = {});
// The same on text already in memory; `name` is used in messages.
CsvTable ParseCsv(std::string_view content, const std::string& name,
                  const CsvReadOptions& options = {});

// Parses one numeric cell (surrounding blanks allowed). Returns false if the
// cell is not a number. An empty cell, "nan" and "NaN" give NaN.
bool ParseCsvNumber(std::string_view cell, double* value);

// Splits one line (without its newline) at `delimiter`; double-quoted cells
// may contain the delimiter ("" is a literal quote). Appends to `cells`.
void SplitCsvLine(std::string_view line, char delimiter,
                  std::vector<std::string_view>* cells);

// Column-wise CSV writer. Numbers are written in fixed notation with the
// given decimals; NaN is an empty cell; +-inf are written "inf"/"-inf".
class CsvWriter {
 public:
  CsvWriter& Add(std::string name, std::vector<double> values, int decimals = 6);
  CsvWriter& AddText(std::string name, std::vector<std::string> values);
  // Throws std::invalid_argument if the columns differ in length.
  std::string Format() const;

 private:
  struct ColumnData {
    std::string name;
    std::vector<double> numbers;
    std::vector<std::string> text;
    int decimals = 6;
    bool is_text = false;
  };
  std::vector<ColumnData> columns_;
};

// One-call form: all columns numeric with the same decimals.
std::string FormatCsv(const std::vector<std::string>& header,
                      const std::vector<std::vector<double>>& columns,
                      int decimals = 6);

}  // namespace ankletune::datasets
