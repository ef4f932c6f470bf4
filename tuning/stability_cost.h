// The stability cost the tuner minimises, from gait metrics.
//
//   J(x) = Σ_d w_S,d λ_S,d/s_S,d + Σ_d w_L,d λ_L,d/s_L,d    d ∈ {ML, AP, VT},
//          s = max(|λ^ref|, 0.05 /stride)
//        + Σ_side w_ML max(0, 1 − MOS_ML,side/MOS_ML,side^ref)
//        + Σ_side w_AP max(0, 1 − MOS_AP,side/MOS_AP,side^ref)
//        + w_qs ((k_qs − K_d)/K_d)²  +  w_reg ‖u − u_start‖²  +  w_fall·fell
//
// The paper judges a controller better when λ is lower and the margins of
// stability higher than with the tibia controller (TC); the references are
// therefore the TC baseline's metrics on the same terrain, which makes every
// term dimensionless and the weights comparable. u is the parameter vector
// scaled to [0, 1] by its bounds. Metric names are those of GaitMetrics.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace ankletune::tuning {

// Flat metric names used in evaluations, results and constraints:
//   lambda_s_{ml,ap,vt}, lambda_l_{ml,ap,vt}           [1/stride]
//   mos_ml_{left,right}_mm, mos_ap_{left,right}_mm      [mm]
//   quasi_stiffness_nm_per_deg (at 60 % stance)         [N·m/deg]
//   peak_motor_power_w, ankle_angle_min_deg, ankle_angle_max_deg, fell (0/1)
using GaitMetrics = std::map<std::string, double>;

// Pulls GaitMetrics out of an analysis.json (gait::AnalyzeSession); absent
// fields are simply not in the map.
GaitMetrics MetricsFromAnalysis(const nlohmann::json& analysis);

// Mean of each metric over several rollouts (metrics missing in some are
// averaged over those that have them).
GaitMetrics AverageMetrics(const std::vector<GaitMetrics>& runs);

struct StabilityWeights {
  double lambda_s[3] = {1.0, 1.0, 1.0};   // ML, AP, VT
  double lambda_l[3] = {1.0, 1.0, 1.0};
  double mos_ml_deficit = 1.0;
  double mos_ap_deficit = 0.5;
  double quasi_stiffness_tracking = 0.0;
  double regularisation = 0.05;
  double fall_penalty = 100.0;
  bool AllZero() const;
};

// Metrics a term of J with a positive weight reads (λ, margins, the
// quasi-stiffness). A metric that could not be computed is not a zero: an
// evaluation or baseline without one of these has no cost.
std::vector<std::string> WeightedMetricNames(const StabilityWeights& weights);
// The weighted metrics absent from `metrics`, comma-separated ("" if none).
std::string MissingWeightedMetrics(const GaitMetrics& metrics, const StabilityWeights& weights);

// J(x). `reference` is the TC baseline; `k_d_nm_per_deg` the candidate's
// K_d (for the tracking term); `u`, `u_start` the scaled parameters.
double StabilityCost(const GaitMetrics& metrics, const GaitMetrics& reference,
                     const StabilityWeights& weights, double k_d_nm_per_deg,
                     const std::vector<double>& u, const std::vector<double>& u_start);

}  // namespace ankletune::tuning
