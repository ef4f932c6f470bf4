#include "tuning/stability_cost.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>

namespace ankletune::tuning {
namespace {

const char* const kDirections[3] = {"ml", "ap", "vt"};
const char* const kSides[2] = {"left", "right"};

void Take(const nlohmann::json& j, const std::vector<std::string>& path, const std::string& name,
          GaitMetrics* out) {
  const nlohmann::json* node = &j;
  for (const auto& key : path) {
    if (!node->is_object() || !node->contains(key)) return;
    node = &(*node)[key];
  }
  if (node->is_number()) {
    const double v = node->get<double>();
    if (std::isfinite(v)) (*out)[name] = v;
  }
}

// λ relative to the baseline's. λ_L sits near zero (it may even be
// negative on a short series), so the scale never drops below kLambdaFloor:
// dividing by a baseline of 0.001 would turn noise into the whole cost.
double Ratio(const GaitMetrics& m, const GaitMetrics& ref, const std::string& name) {
  constexpr double kLambdaFloor_per_stride = 0.05;
  const auto a = m.find(name);
  const auto b = ref.find(name);
  if (a == m.end()) return 0.0;
  const double scale =
      b == ref.end() ? 1.0 : std::max(std::abs(b->second), kLambdaFloor_per_stride);
  return a->second / scale;
}

double Deficit(const GaitMetrics& m, const GaitMetrics& ref, const std::string& name) {
  const auto a = m.find(name);
  const auto b = ref.find(name);
  if (a == m.end() || b == ref.end() || !(b->second > 0)) return 0.0;
  return std::max(0.0, 1.0 - a->second / b->second);
}

}  // namespace

GaitMetrics MetricsFromAnalysis(const nlohmann::json& a) {
  GaitMetrics m;
  for (const char* d : kDirections) {
    Take(a, {"lyapunov", d, "lambda_s", "mean"}, std::string("lambda_s_") + d, &m);
    Take(a, {"lyapunov", d, "lambda_l", "mean"}, std::string("lambda_l_") + d, &m);
  }
  for (const char* s : kSides) {
    Take(a, {"mos", s, "ml_mm", "mean"}, std::string("mos_ml_") + s + "_mm", &m);
    Take(a, {"mos", s, "ap_mm", "mean"}, std::string("mos_ap_") + s + "_mm", &m);
  }
  Take(a, {"quasi_stiffness", "at_60pct_stance_nm_per_deg"}, "quasi_stiffness_nm_per_deg", &m);
  Take(a, {"quasi_stiffness", "mean_20_85_nm_per_deg"}, "quasi_stiffness_mean_nm_per_deg", &m);
  return m;
}

GaitMetrics AverageMetrics(const std::vector<GaitMetrics>& runs) {
  std::map<std::string, std::pair<double, int>> acc;
  for (const auto& r : runs) {
    for (const auto& [k, v] : r) {
      acc[k].first += v;
      acc[k].second += 1;
    }
  }
  GaitMetrics out;
  for (const auto& [k, sum_n] : acc) out[k] = sum_n.first / sum_n.second;
  return out;
}

bool StabilityWeights::AllZero() const {
  double s = mos_ml_deficit + mos_ap_deficit + quasi_stiffness_tracking;
  for (int d = 0; d < 3; ++d) s += lambda_s[d] + lambda_l[d];
  return !(s > 0.0);
}

std::vector<std::string> WeightedMetricNames(const StabilityWeights& w) {
  std::vector<std::string> names;
  for (int d = 0; d < 3; ++d) {
    if (w.lambda_s[d] > 0) names.push_back(std::string("lambda_s_") + kDirections[d]);
    if (w.lambda_l[d] > 0) names.push_back(std::string("lambda_l_") + kDirections[d]);
  }
  for (const char* s : kSides) {
    if (w.mos_ml_deficit > 0) names.push_back(std::string("mos_ml_") + s + "_mm");
    if (w.mos_ap_deficit > 0) names.push_back(std::string("mos_ap_") + s + "_mm");
  }
  if (w.quasi_stiffness_tracking > 0) names.push_back("quasi_stiffness_nm_per_deg");
  return names;
}

std::string MissingWeightedMetrics(const GaitMetrics& metrics, const StabilityWeights& w) {
  std::string missing;
  for (const std::string& name : WeightedMetricNames(w)) {
    if (metrics.count(name) == 0) missing += (missing.empty() ? "" : ", ") + name;
  }
  return missing;
}

double StabilityCost(const GaitMetrics& metrics, const GaitMetrics& reference,
                     const StabilityWeights& w, double k_d_nm_per_deg,
                     const std::vector<double>& u, const std::vector<double>& u_start) {
  double j = 0.0;
  for (int d = 0; d < 3; ++d) {
    j += w.lambda_s[d] * Ratio(metrics, reference, std::string("lambda_s_") + kDirections[d]);
    j += w.lambda_l[d] * Ratio(metrics, reference, std::string("lambda_l_") + kDirections[d]);
  }
  for (const char* s : kSides) {
    j += w.mos_ml_deficit * Deficit(metrics, reference, std::string("mos_ml_") + s + "_mm");
    j += w.mos_ap_deficit * Deficit(metrics, reference, std::string("mos_ap_") + s + "_mm");
  }
  const auto qs = metrics.find("quasi_stiffness_nm_per_deg");
  if (w.quasi_stiffness_tracking > 0 && qs != metrics.end() && k_d_nm_per_deg > 0) {
    j += w.quasi_stiffness_tracking * std::pow((qs->second - k_d_nm_per_deg) / k_d_nm_per_deg, 2);
  }
  double reg = 0.0;
  for (size_t i = 0; i < u.size() && i < u_start.size(); ++i) reg += std::pow(u[i] - u_start[i], 2);
  j += w.regularisation * reg;
  const auto fell = metrics.find("fell");
  if (fell != metrics.end() && fell->second > 0) j += w.fall_penalty * fell->second;
  return j;
}

}  // namespace ankletune::tuning
