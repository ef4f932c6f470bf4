// Ankle quasi-stiffness along stance: the slope dM/dq of the mean
// moment-angle curve (Rouse, Gregg & Hargrove 2012, "The difference between
// stiffness and quasi-stiffness in the context of biomechanical modeling";
// paper, Results "Admittance controller": mean curve over 175 strides,
// stance = first 60 % of the cycle, reported over 20-85 % of stance).
//
// Estimator, per 1 % stance bin p: a robust local-linear fit M ≈ a + k·q of
// the mean curve's points within ±half_width_pct of p, tricube-weighted in
// stance %, with Huber reweighting (IRLS, scale from the MAD) so a few
// outlying points of the mean curve do not tilt the line; k is the
// quasi-stiffness at p. This is a smooth (kernel) fit of M(q) along stance:
// for an exactly linear M = K·(q - q0) it returns K at every bin. The
// confidence interval is the percentile bootstrap over strides (strides
// resampled with replacement, mean curves and slopes recomputed).
//
//   QuasiStiffnessResult r = EstimateQuasiStiffness(angle_rad, moment_nm);
//   r.at_60pct_nm_per_rad, r.mean_20_85_nm_per_rad, r.value_nm_per_rad[p]
// Inside SI (N·m/rad); ToJson reports N·m/deg as users and the paper do.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "gait/analysis.h"

namespace ankletune::ident {

struct QuasiStiffnessOptions {
  int window_start_pct = 20;
  int window_end_pct = 85;
  int summary_pct = 60;           // "at 60 % of stance"
  double half_width_pct = 5.0;    // local fit half-width
  size_t bootstrap_samples = 200;
  double ci_level = 0.95;
  unsigned seed = 1;
  int huber_iterations = 5;
  double huber_k = 1.345;         // in robust standard deviations
  bool IsValid(std::string* error) const;
};

struct QuasiStiffnessResult {
  // One entry per bin window_start_pct..window_end_pct.
  std::vector<int> stance_pct;
  std::vector<double> value_nm_per_rad, ci_low_nm_per_rad, ci_high_nm_per_rad;
  double at_60pct_nm_per_rad = 0.0, at_60pct_ci_low = 0.0, at_60pct_ci_high = 0.0;
  double mean_20_85_nm_per_rad = 0.0, mean_20_85_ci_low = 0.0, mean_20_85_ci_high = 0.0;
  size_t n_strides = 0;
  // The mean stance curves (101 points, 0..100 % stance).
  std::vector<double> mean_angle_rad, mean_moment_nm;
  // Admittance-controller trials: K_d and how well it was tracked.
  std::optional<double> k_d_nm_per_rad;
  double tracking_error_at_60pct_nm_per_rad = 0.0;  // value - K_d
  double tracking_rms_nm_per_rad = 0.0;             // over the window
  QuasiStiffnessOptions options;
};

// angle_rad and moment_nm: one row per stride, 101 points over stance.
// Throws std::invalid_argument for empty input, rows of another length, or
// invalid options.
QuasiStiffnessResult EstimateQuasiStiffness(const std::vector<std::vector<double>>& angle_rad,
                                            const std::vector<std::vector<double>>& moment_nm,
                                            const QuasiStiffnessOptions& options = {},
                                            std::optional<double> k_d_nm_per_rad = std::nullopt);

// The slope at each stance bin of one pair of mean curves (101 points), no
// bootstrap: the estimator itself.
std::vector<double> LocalSlopes(const std::vector<double>& angle_rad,
                                const std::vector<double>& moment_nm,
                                const QuasiStiffnessOptions& options = {});

// analysis.json's "quasi_stiffness" object (gait/README.md), N·m/deg.
nlohmann::json ToJson(const QuasiStiffnessResult& result);

// The estimator gait::AnalyzeSession calls (AnalysisOptions::quasi_stiffness).
gait::QuasiStiffnessEstimator MakeQuasiStiffnessEstimator(const QuasiStiffnessOptions& options = {});

}  // namespace ankletune::ident
