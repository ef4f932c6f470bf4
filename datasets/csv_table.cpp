#include "datasets/csv_table.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <system_error>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "datasets/number_rule.h"
#include "datasets/session.h"

namespace ankletune::datasets {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

bool IsBlank(std::string_view line) { return Trim(line).empty(); }

std::string Unquote(std::string_view cell) {
  cell = Trim(cell);
  if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') {
    std::string out;
    for (size_t i = 1; i + 1 < cell.size(); ++i) {
      out.push_back(cell[i]);
      if (cell[i] == '"' && i + 2 < cell.size() && cell[i + 1] == '"') ++i;
    }
    return out;
  }
  return std::string(cell);
}

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (size_t i = 0; i < names.size(); ++i) {
    if (i) out += ", ";
    out += names[i];
  }
  return out;
}

// Iterates the lines of a buffer, tracking 1-based line numbers.
class LineCursor {
 public:
  explicit LineCursor(std::string_view text) : text_(text) {
    // A UTF-8 byte-order mark (spreadsheet exports) is not part of the header.
    if (text_.size() >= 3 && text_.substr(0, 3) == "\xEF\xBB\xBF") pos_ = 3;
  }
  bool Next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view l = text_.substr(pos_, end - pos_);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    *line = l;
    pos_ = end + 1;
    ++line_;
    return true;
  }
  size_t line() const { return line_; }

 private:
  std::string_view text_;
  size_t pos_ = 0;
  size_t line_ = 0;
};

// One read() into a buffer of the file's size: several times faster than
// streaming through an ifstream for the multi-megabyte marker files.
std::string ReadWholeFile(const std::filesystem::path& path) {
  std::error_code dir_ec;
  if (std::filesystem::is_directory(path, dir_ec)) return ReadFile(path);  // throws, naming it
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return ReadFile(path);  // throws with the reason
  std::string content;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec) content.resize(static_cast<size_t>(size));
  const size_t got = content.empty() ? 0 : std::fread(content.data(), 1, content.size(), f);
  content.resize(got);
  // Files that grow or report no size (pipes) are read to the end.
  char buf[65536];
  size_t n = 0;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) content.append(buf, n);
  const bool failed = std::ferror(f) != 0;
  std::fclose(f);
  if (failed) throw InputError(path.string() + ": read failed");
  return content;
}

}  // namespace

bool ParseCsvNumber(std::string_view cell, double* value) {
  cell = Trim(cell);
  if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') {
    cell = Trim(cell.substr(1, cell.size() - 2));
  }
  if (cell.empty()) {
    *value = kNaN;
    return true;
  }
  if (cell.front() == '+') cell.remove_prefix(1);
  const char* first = cell.data();
  const char* last = cell.data() + cell.size();
  const auto [ptr, ec] = std::from_chars(first, last, *value);
  if (ec == std::errc::result_out_of_range) return false;
  return ec == std::errc() && ptr == last;
}

void SplitCsvLine(std::string_view line, char delimiter,
                  std::vector<std::string_view>* cells) {
  if (line.find('"') == std::string_view::npos) {
    size_t start = 0;
    while (true) {
      const size_t end = line.find(delimiter, start);
      if (end == std::string_view::npos) {
        cells->push_back(line.substr(start));
        return;
      }
      cells->push_back(line.substr(start, end - start));
      start = end + 1;
    }
  }
  // Quoted cells: a delimiter inside quotes does not split.
  size_t start = 0;
  bool in_quotes = false;
  for (size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '"') {
      in_quotes = !in_quotes;
    } else if (line[i] == delimiter && !in_quotes) {
      cells->push_back(line.substr(start, i - start));
      start = i + 1;
    }
  }
  cells->push_back(line.substr(start));
}

int CsvTable::ColumnIndex(const std::string& name) const {
  if (!index.empty()) {
    const auto it = index.find(name);
    return it == index.end() ? -1 : static_cast<int>(it->second);
  }
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

const std::vector<double>& CsvTable::Column(const std::string& name) const {
  const int i = ColumnIndex(name);
  if (i < 0) {
    throw InputError(path + ": missing column '" + name + "' (have: " +
                     JoinNames(header) + ")");
  }
  return columns[static_cast<size_t>(i)];
}

const std::vector<std::string>& CsvTable::TextColumn(const std::string& name) const {
  const auto it = text.find(name);
  if (it == text.end()) {
    throw InputError(path + ": missing column '" + name + "' (have: " +
                     JoinNames(header) + ")");
  }
  return it->second;
}

std::string CsvTable::Where(size_t row) const {
  return path + ":" + std::to_string(row < line_of_row.size() ? line_of_row[row] : 0);
}

CsvTable ParseCsv(std::string_view content, const std::string& name,
                  const CsvReadOptions& options) {
  CsvTable table;
  table.path = name;
  LineCursor cursor(content);
  std::string_view line;
  for (size_t i = 0; i < options.skip_lines; ++i) {
    if (!cursor.Next(&line)) break;
  }
  const auto is_comment = [&](std::string_view l) {
    return !options.comment_prefix.empty() &&
           Trim(l).substr(0, options.comment_prefix.size()) == options.comment_prefix;
  };

  bool have_header = false;
  while (cursor.Next(&line)) {
    if (IsBlank(line) || is_comment(line)) continue;
    have_header = true;
    break;
  }
  if (!have_header) throw InputError(name + ": empty file (expected a header row)");
  table.header_line = cursor.line();

  const auto check_length = [&](std::string_view l, size_t line_no) {
    if (l.size() > options.max_line_bytes) {
      throw InputError(name + ":" + std::to_string(line_no) + ": line of " +
                       std::to_string(l.size()) + " bytes, at most " +
                       std::to_string(options.max_line_bytes) + " allowed");
    }
  };
  check_length(line, table.header_line);
  std::vector<std::string_view> cells;
  SplitCsvLine(line, options.delimiter, &cells);
  if (cells.size() > options.max_columns) {
    throw InputError(name + ":" + std::to_string(table.header_line) + ": header of " +
                     std::to_string(cells.size()) + " columns, at most " +
                     std::to_string(options.max_columns) + " allowed");
  }
  for (const auto cell : cells) table.header.push_back(Unquote(cell));
  // A trailing delimiter (some exports) gives empty names at the end: drop
  // them, and require the matching data cells to be empty.
  while (!table.header.empty() && table.header.back().empty()) table.header.pop_back();
  const size_t width = table.header.size();
  if (width == 0) throw InputError(name + ":" + std::to_string(table.header_line) +
                                   ": empty header row");
  for (size_t i = 0; i < width; ++i) {
    if (table.header[i].empty()) {
      throw InputError(name + ":" + std::to_string(table.header_line) + ": column " +
                       std::to_string(i + 1) + " has an empty name");
    }
    const auto [it, fresh] = table.index.emplace(table.header[i], i);
    if (!fresh) {
      throw InputError(name + ":" + std::to_string(table.header_line) +
                       ": duplicated column '" + table.header[i] + "' (columns " +
                       std::to_string(it->second + 1) + " and " + std::to_string(i + 1) + ")");
    }
  }

  std::vector<char> is_text(width, 0), requires_value(width, options.allow_empty_cells ? 0 : 1);
  std::vector<std::optional<PlausibleRange>> range(width);
  for (size_t i = 0; i < width; ++i) {
    const std::string& h = table.header[i];
    range[i] = PlausibleRangeOf(h);
    if (std::find(options.text_columns.begin(), options.text_columns.end(), h) !=
        options.text_columns.end()) {
      is_text[i] = 1;
      table.text[h];
    }
    if (std::find(options.columns_requiring_values.begin(),
                  options.columns_requiring_values.end(),
                  h) != options.columns_requiring_values.end()) {
      requires_value[i] = 1;
    }
  }

  const size_t expected_rows =
      static_cast<size_t>(std::count(content.begin(), content.end(), '\n')) + 1;
  table.columns.assign(width, {});
  for (auto& c : table.columns) c.reserve(expected_rows);
  table.line_of_row.reserve(expected_rows);

  while (cursor.Next(&line)) {
    // In a one-column file an empty line is an empty cell, not a blank line.
    if ((width > 1 && IsBlank(line)) || is_comment(line)) continue;
    const size_t line_no = cursor.line();
    check_length(line, line_no);
    cells.clear();
    SplitCsvLine(line, options.delimiter, &cells);
    while (cells.size() > width && Trim(cells.back()).empty()) cells.pop_back();
    if (cells.size() != width) {
      throw InputError(name + ":" + std::to_string(line_no) + ": " +
                       std::to_string(cells.size()) + " cells, expected " +
                       std::to_string(width) + " (one per header column)");
    }
    for (size_t c = 0; c < width; ++c) {
      if (is_text[c]) {
        table.text[table.header[c]].push_back(Unquote(cells[c]));
        table.columns[c].push_back(kNaN);
        continue;
      }
      double v = 0.0;
      const auto where = [&] {
        return name + ":" + std::to_string(line_no) + ":" + std::to_string(c + 1);
      };
      if (!ParseCsvNumber(cells[c], &v)) {
        const std::string text(Trim(cells[c]));
        // A number too large for a double: the finite-number rule's words.
        char* end = nullptr;
        const double big = std::strtod(text.c_str(), &end);
        if (!text.empty() && end == text.c_str() + text.size()) {
          RequireNumber(big, text, where(), "column '" + table.header[c] + "'", range[c]);
        }
        throw InputError(name + ":" + std::to_string(line_no) + ": column '" +
                         table.header[c] + "': '" + std::string(Trim(cells[c])) +
                         "' is not a number");
      }
      if (requires_value[c] && std::isnan(v)) {
        throw InputError(name + ":" + std::to_string(line_no) + ": column '" +
                         table.header[c] + "': empty cell, expected a number");
      }
      if (!std::isnan(v)) {
        if (!std::isfinite(v) || (range[c] && (v < range[c]->min || v > range[c]->max))) {
          RequireNumber(v, Trim(cells[c]), where(), "column '" + table.header[c] + "'", range[c]);
        }
      }
      table.columns[c].push_back(v);
    }
    table.line_of_row.push_back(line_no);
  }
  return table;
}

CsvTable ReadCsv(const std::filesystem::path& path, const CsvReadOptions& options) {
  if (!std::filesystem::exists(path)) {
    throw InputError(path.string() + ": missing file");
  }
  return ParseCsv(ReadWholeFile(path), path.string(), options);
}

CsvWriter& CsvWriter::Add(std::string name, std::vector<double> values, int decimals) {
  ColumnData c;
  c.name = std::move(name);
  c.numbers = std::move(values);
  c.decimals = std::clamp(decimals, 0, 17);
  columns_.push_back(std::move(c));
  return *this;
}

CsvWriter& CsvWriter::AddText(std::string name, std::vector<std::string> values) {
  ColumnData c;
  c.name = std::move(name);
  c.text = std::move(values);
  c.is_text = true;
  columns_.push_back(std::move(c));
  return *this;
}

std::string CsvWriter::Format() const {
  size_t rows = 0;
  for (size_t i = 0; i < columns_.size(); ++i) {
    const size_t n = columns_[i].is_text ? columns_[i].text.size() : columns_[i].numbers.size();
    if (i == 0) rows = n;
    if (n != rows) {
      throw std::invalid_argument("CsvWriter: column '" + columns_[i].name + "' has " +
                                  std::to_string(n) + " rows, expected " +
                                  std::to_string(rows));
    }
  }
  std::string out;
  out.reserve(64 + rows * columns_.size() * 10);
  for (size_t i = 0; i < columns_.size(); ++i) {
    if (i) out.push_back(',');
    out += columns_[i].name;
  }
  out.push_back('\n');
  // Large enough for any double in fixed notation with 17 decimals.
  char buf[400];
  for (size_t r = 0; r < rows; ++r) {
    for (size_t i = 0; i < columns_.size(); ++i) {
      if (i) out.push_back(',');
      const ColumnData& c = columns_[i];
      if (c.is_text) {
        out += c.text[r];
        continue;
      }
      const double v = c.numbers[r];
      if (std::isnan(v)) continue;
      if (std::isinf(v)) {
        out += v > 0 ? "inf" : "-inf";
        continue;
      }
      const auto res = std::to_chars(buf, buf + sizeof(buf), v,
                                     std::chars_format::fixed, c.decimals);
      out.append(buf, res.ptr);
    }
    out.push_back('\n');
  }
  return out;
}

std::string FormatCsv(const std::vector<std::string>& header,
                      const std::vector<std::vector<double>>& columns, int decimals) {
  if (header.size() != columns.size()) {
    throw std::invalid_argument("FormatCsv: " + std::to_string(header.size()) +
                                " names for " + std::to_string(columns.size()) +
                                " columns");
  }
  CsvWriter w;
  for (size_t i = 0; i < header.size(); ++i) w.Add(header[i], columns[i], decimals);
  return w.Format();
}

}  // namespace ankletune::datasets
