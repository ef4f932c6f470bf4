// Number and side helpers shared by the writers of analysis.json and its
// CSVs (gait/analysis.cpp, analysis_steps.cpp, controlled_dorsiflexion.cpp,
// analysis_csv.cpp): JSON has no NaN, so a missing value is null.
#pragma once

#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

namespace ankletune::gait::analysis_json {

inline const char* SideName(int side) { return side == 0 ? "left" : "right"; }

inline nlohmann::json Num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

inline nlohmann::json Nums(const std::vector<double>& v, double scale = 1.0) {
  nlohmann::json a = nlohmann::json::array();
  for (double x : v) a.push_back(Num(x * scale));
  return a;
}

}  // namespace ankletune::gait::analysis_json
