// The paper's tables (its Tables of λ_S, λ_L per direction and MOS per side)
// as Markdown and HTML: a generic layout plus the marking rule, bold when
// the AC trial improved on its TC baseline and an asterisk when the rank-sum
// p-value is below alpha (the paper uses p < 0.01).
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace ankletune::reports {

struct Table {
  std::string title;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;   // cells as Markdown text
};

// A value with the paper's marks: "**0.123***" style; decimals fixed.
std::string MarkedCell(double value, bool improved, double p_value, double alpha = 0.01, int decimals = 3);

// Pipe table with a header separator; cells padded to the column width.
std::string MarkdownTable(const Table& table);

// The same table as HTML; **x** becomes <b>x</b>.
std::string HtmlTable(const Table& table);

// Tables from a comparison.json (gait/compare.h): per terrain, λ_S and λ_L
// per direction and MOS per side, one row per subject and controller plus the
// average across subjects.
std::vector<Table> ComparisonTables(const nlohmann::json& comparison, double alpha = 0.01);

}  // namespace ankletune::reports
