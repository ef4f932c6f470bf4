#include "reports/tables.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstring>
#include <set>

#include <nlohmann/json.hpp>

namespace ankletune::reports {

using nlohmann::json;

std::string MarkedCell(double value, bool improved, double p_value, double alpha, int decimals) {
  if (!std::isfinite(value)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  // A value that rounds to zero prints as 0.000, not -0.000.
  if (buf[0] == '-' && std::strspn(buf + 1, "0.") == std::strlen(buf + 1)) std::memmove(buf, buf + 1, std::strlen(buf));
  std::string s = buf;
  if (improved) s = "**" + s + "**";
  // NaN p (no test) never earns the asterisk.
  if (std::isfinite(p_value) && p_value < alpha) s += "*";
  return s;
}

namespace {

// Display width: count UTF-8 code points, not bytes (±, λ, –).
size_t Width(const std::string& s) {
  size_t n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

std::string Pad(const std::string& s, size_t w) { return s + std::string(w - std::min(w, Width(s)), ' '); }

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

std::string HtmlCell(const std::string& md) {
  std::string e = Escape(md);
  std::string out;
  bool open = false;
  for (size_t i = 0; i < e.size(); ++i) {
    if (e.compare(i, 2, "**") == 0) {
      out += open ? "</b>" : "<b>";
      open = !open;
      ++i;
    } else {
      out += e[i];
    }
  }
  if (open) out += "</b>";
  return out;
}

double Num(const json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::numeric_limits<double>::quiet_NaN();
  return j[key].get<double>();
}

json Get(const json& j, const char* key) {
  return j.is_object() && j.contains(key) ? j[key] : json();
}

bool Flag(const json& j, const char* key) {
  return j.is_object() && j.contains(key) && j[key].is_boolean() && j[key].get<bool>();
}

std::string AlphaText(double alpha) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%g", alpha);
  return buf;
}

// The p-value behind a λ cell's asterisk: the comparison's rank-sum p_s /
// p_l; when a comparison only says significant_s / significant_l, that flag
// (true = 0, below any alpha); NaN = no test, no asterisk.
double LambdaP(const json& l, const std::string& w) {
  const double p = Num(l, ("p_" + w).c_str());
  if (std::isfinite(p)) return p;
  return Flag(l, ("significant_" + w).c_str()) ? 0.0 : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

std::string MarkdownTable(const Table& t) {
  const size_t cols = t.header.size();
  std::vector<size_t> w(cols, 3);
  for (size_t c = 0; c < cols; ++c) w[c] = std::max(w[c], Width(t.header[c]));
  for (const auto& r : t.rows)
    for (size_t c = 0; c < cols && c < r.size(); ++c) w[c] = std::max(w[c], Width(r[c]));
  std::string s;
  if (!t.title.empty()) s += "**" + t.title + "**\n\n";
  auto line = [&](const std::vector<std::string>& cells) {
    s += "|";
    for (size_t c = 0; c < cols; ++c) s += " " + Pad(c < cells.size() ? cells[c] : "", w[c]) + " |";
    s += "\n";
  };
  line(t.header);
  s += "|";
  for (size_t c = 0; c < cols; ++c) s += std::string(w[c] + 2, '-') + "|";
  s += "\n";
  for (const auto& r : t.rows) line(r);
  return s;
}

std::string HtmlTable(const Table& t) {
  std::string s = "<table class=\"paper\">";
  if (!t.title.empty()) s += "<caption>" + Escape(t.title) + "</caption>";
  s += "<thead><tr>";
  for (const auto& h : t.header) s += "<th>" + HtmlCell(h) + "</th>";
  s += "</tr></thead><tbody>";
  for (const auto& r : t.rows) {
    s += "<tr>";
    for (const auto& c : r) s += "<td>" + HtmlCell(c) + "</td>";
    s += "</tr>";
  }
  return s + "</tbody></table>\n";
}

std::vector<Table> ComparisonTables(const json& comparison, double alpha) {
  std::vector<Table> out;
  if (!comparison.contains("trials") || !comparison["trials"].is_array()) return out;
  std::set<std::string> terrains;
  for (const auto& t : comparison["trials"]) terrains.insert(t.value("terrain", ""));
  static const char* kDirs[3] = {"ml", "ap", "vt"};
  static const char* kSides[2] = {"left", "right"};
  for (const std::string& terrain : terrains) {
    Table lam{"Lyapunov exponents, terrain " + terrain + " (bold = lower than TC, * = p < " +
                  AlphaText(alpha) + ")",
              {"Subject", "Controller", "λS ML", "λL ML", "λS AP", "λL AP", "λS VT", "λL VT"}, {}};
    Table mos{"Margin of stability [mm], terrain " + terrain + " (bold = wider than TC, * = p < " +
                  AlphaText(alpha) + ")",
              {"Subject", "Controller", "MOS_ML left", "MOS_AP left", "MOS_ML right", "MOS_AP right"}, {}};
    auto add = [&](const json& j, const std::string& subject) {
      std::vector<std::string> lr{subject, j.value("controller", "")};
      for (const char* d : kDirs) {
        const json l = Get(Get(j, "lyapunov"), d);
        lr.push_back(MarkedCell(Num(Get(l, "lambda_s"), "mean"), Flag(l, "improved_s"), LambdaP(l, "s"), alpha));
        lr.push_back(MarkedCell(Num(Get(l, "lambda_l"), "mean"), Flag(l, "improved_l"), LambdaP(l, "l"), alpha));
      }
      lam.rows.push_back(lr);
      std::vector<std::string> mr{subject, j.value("controller", "")};
      for (const char* side : kSides) {
        for (const char* k : {"ml_mm", "ap_mm"}) {
          const json m = Get(Get(Get(j, "mos"), side), k);
          mr.push_back(MarkedCell(Num(m, "mean"), Flag(m, "improved"), Num(m, "p"), alpha, 1));
        }
      }
      mos.rows.push_back(mr);
    };
    for (const auto& t : comparison["trials"])
      if (t.value("terrain", "") == terrain) add(t, t.value("subject", ""));
    if (comparison.contains("averages"))
      for (const auto& a : comparison["averages"])
        if (a.value("terrain", "") == terrain) add(a, "Average");
    out.push_back(lam);
    out.push_back(mos);
  }
  return out;
}

}  // namespace ankletune::reports
