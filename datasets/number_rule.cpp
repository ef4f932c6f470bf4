#include "datasets/number_rule.h"

#include <cmath>
#include <cstdio>

#include "datasets/input_error.h"

namespace ankletune::datasets {
namespace {

struct SuffixRange {
  std::string_view suffix;
  PlausibleRange range;
};

// Longest suffixes first: "_deg_per_s" before "_s", "_nm_per_deg" before "_deg".
constexpr SuffixRange kRanges[] = {
    {"_nms_per_deg", {-1e3, 1e3, "N·m·s/deg"}},
    {"_nm_per_deg", {-1e3, 1e3, "N·m/deg"}},
    {"_mm_per_deg", {-1e3, 1e3, "mm/deg"}},
    {"_kn_per_m", {0.0, 1e6, "kN/m"}},
    {"_deg_per_s", {-1e4, 1e4, "deg/s"}},
    {"_m_per_s", {-100.0, 100.0, "m/s"}},
    {"_deg", {-720.0, 720.0, "deg"}},
    {"_mm", {-1e6, 1e6, "mm"}},  // a kilometre: an overground walk, not a unit slip
    {"_nm", {-1e4, 1e4, "N·m"}},
    {"_n", {-1e5, 1e5, "N"}},
    {"_hz", {0.0, 1e6, "Hz"}},
    {"_kg", {0.0, 1e3, "kg"}},
    {"_m", {-1e3, 1e3, "m"}},
    {"_s", {-1e6, 1e6, "s"}},
};

bool EndsWith(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

std::optional<PlausibleRange> PlausibleRangeOf(std::string_view name) {
  if (name == "time_s") return PlausibleRange{-1e6, 1e6, "s"};
  for (const auto& r : kRanges) {
    if (EndsWith(name, r.suffix)) return r.range;
    // A rate not in the table (k_ground_n_per_m) is not its last unit.
    if (r.suffix == "_m_per_s" && name.find("_per_") != std::string_view::npos) {
      return std::nullopt;
    }
  }
  return std::nullopt;
}

std::string CompactNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string NumberProblem(double v, const std::optional<PlausibleRange>& range) {
  if (!std::isfinite(v)) return "is not finite";
  if (range && (v < range->min || v > range->max)) {
    return "is outside the plausible range " + CompactNumber(range->min) + ".." +
           CompactNumber(range->max) + " " + std::string(range->unit);
  }
  return {};
}

void RequireNumber(double v, std::string_view as_written, const std::string& where,
                   const std::string& what, const std::optional<PlausibleRange>& range) {
  const std::string problem = NumberProblem(v, range);
  if (problem.empty()) return;
  std::string text = as_written.empty() ? CompactNumber(v) : std::string(as_written);
  // A 300-digit cell is quoted by its head and its magnitude, not whole.
  if (text.size() > 24) text = text.substr(0, 12) + "... (" + CompactNumber(v) + ")";
  throw InputError(where + ": " + what + ": " + text + " " + problem);
}

}  // namespace ankletune::datasets
