// Reading the result JSON the report takes (analysis.json, comparison.json,
// lut.json, fit_report.json, result.json) without trusting its shape: a
// missing key or a non-number is "absent", never an exception, so a figure
// whose inputs are missing is skipped with a note instead of failing.
#pragma once

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace ankletune::reports::json_access {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline bool IsNum(const nlohmann::json& j) { return j.is_number(); }

inline std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

inline const nlohmann::json* Path(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  const nlohmann::json* p = &j;
  for (const char* k : keys) {
    if (!p->is_object() || !p->contains(k)) return nullptr;
    p = &(*p)[k];
  }
  return p;
}

// The number at `keys`, or NaN.
inline double Number(const nlohmann::json& j, std::initializer_list<const char*> keys) {
  const nlohmann::json* p = Path(j, keys);
  return p && p->is_number() ? p->get<double>() : kNaN;
}

inline std::string Text(const nlohmann::json& j, std::initializer_list<const char*> keys, const std::string& fallback = "") {
  const nlohmann::json* p = Path(j, keys);
  return p && p->is_string() ? p->get<std::string>() : fallback;
}

// Numbers of a JSON array (NaN for anything else), or empty.
inline std::vector<double> Numbers(const nlohmann::json* a) {
  std::vector<double> v;
  if (!a || !a->is_array()) return v;
  for (const nlohmann::json& e : *a) v.push_back(e.is_number() ? e.get<double>() : kNaN);
  return v;
}

}  // namespace ankletune::reports::json_access
