// Robust, smoothed, x-monotone fit of one moment surface M = S(x, q) from
// scattered samples: the numerical core of the LUT1 fit (issue 4).
//
//   minimise  sum_i rho((S(x_i, q_i) - M_i)^2)                    data, robust
//           + lambda * (N / n_cp) * sum (third differences of c)^2     smoothness
//           + w_mono * sum max(0, delta - (c[i+1][j] - c[i][j]))^2    dS/dx > 0
//
// over the control points c of a cubic BsplineSurface (Ceres parameters, one
// parameter block per control point, SPARSE_NORMAL_CHOLESKY). rho is Ceres'
// HuberLoss / CauchyLoss with the scale s = 1.4826 * MAD of a first
// least-squares pass (Huber a = 1.345 s, Cauchy b = 2.385 s: the 95 %
// Gaussian-efficiency constants, Huber 1981 / Holland & Welsch 1977).
//
// lambda is chosen by k-fold cross-validation on the normal equations of the
// problem linearised at the first pass (fixed IRLS weights), which is cheap
// because S is linear in c; folds are random contiguous time blocks so that
// neighbouring (correlated) samples do not leak between train and test.
//
// Standard errors: s^2 * b^T H^{-1} b with H = A^T W A + lambda P the
// penalised normal matrix at the solution (W the robust IRLS weights): the
// Bayesian posterior variance of a penalised spline (Wahba 1983), whose
// intervals include the smoothing bias and have near-nominal average coverage.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ident/bspline_surface.h"

namespace ankletune::ident {

enum class RobustLoss { kNone = 0, kHuber = 1, kCauchy = 2 };
const char* RobustLossName(RobustLoss loss);

struct CvPoint {
  double smoothness_weight = 0.0;
  double cv_rms_nm = 0.0;  // RMS of held-out residuals of inlier samples
};

struct SurfaceFitOptions {
  int nx = 24, ny = 24;  // control points per axis
  double x_min = 0.0, x_max = 1.0, y_min = 0.0, y_max = 1.0;
  RobustLoss loss = RobustLoss::kHuber;
  // Candidate smoothness weights for cross-validation (dimensionless, see the
  // objective above). A value >= 0 in fixed_smoothness_weight skips CV.
  std::vector<double> smoothness_weights = {1e-4, 1e-3, 1e-2, 1e-1, 1.0, 10.0, 100.0};
  double fixed_smoothness_weight = -1.0;
  // Difference order of the smoothness penalty: 2 (second differences and
  // twist, null space planes) or 3 (third differences, null space
  // biquadratics: no flattening at the domain edges).
  int penalty_order = 3;
  int cv_folds = 5;
  int cv_block_samples = 50;
  // Smallest control-point slope dS/dx the monotonicity penalty allows.
  double min_slope_x = 0.0;
  bool enforce_monotone_x = true;
  int max_iterations = 50;
  int num_threads = 2;
  bool verbose = false;  // Ceres per-iteration summary to stdout
  uint64_t seed = 1;
  std::function<void(const std::string&)> progress;  // one line per stage

  bool IsValid(std::string* error) const;
};

struct SurfaceFitResult {
  BsplineSurface surface;
  // The robust fit before the monotonicity penalty (used to tell data that
  // are not monotone in x from a penalty that merely trims noise).
  BsplineSurface unconstrained;
  double robust_scale_nm = 0.0;   // 1.4826 * MAD of the final residuals
  double smoothness_weight = 0.0;
  std::vector<CvPoint> cv_curve;  // empty when the weight was fixed
  double cv_rms_nm = 0.0;
  std::vector<double> residuals_nm;  // S(x_i, q_i) - M_i, final
  size_t n_outliers = 0;             // |r| > kOutlierScale * s
  double rms_inlier_nm = 0.0;
  double mae_inlier_nm = 0.0;
  std::vector<double> std_err_nm;    // at the requested points
  int ceres_iterations = 0;
  bool ceres_usable = false;
  double ceres_time_s = 0.0;
  std::string ceres_report;
};

// Residuals beyond this many robust scales count as outliers in the report.
inline constexpr double kOutlierScale = 3.5;

// Fits S to (x, y, m) (equal lengths, finite). se_points are the (x, y)
// where standard errors are wanted. Throws std::invalid_argument on bad
// options (callers at host boundaries validate first and throw InputError).
SurfaceFitResult FitSurface(const std::vector<double>& x, const std::vector<double>& y,
                            const std::vector<double>& m, const SurfaceFitOptions& options,
                            const std::vector<std::array<double, 2>>& se_points);

}  // namespace ankletune::ident
