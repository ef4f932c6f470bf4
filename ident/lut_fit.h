// LUT1/LUT2/LUT3 from bench calibration sweeps (issue 4): the pipeline a lab
// engineer runs after a calibration.
//
//   1. Samples: all sweeps pooled, NaN rows skipped and counted; the domain
//      is the data's extent (or given); branches from the branch column or,
//      when absent, from the motion direction (dx/dt > 0 loading).
//   2. Surface: FitSurface (ident/lut_surface_fit.h) per branch when both
//      loading and unloading have data, else once; the exported surface is
//      the mean of the branches (or one branch, if asked), the hysteresis gap
//      is S_loading - S_unloading averaged over the covered LUT1 nodes.
//   3. LUT1 = S at the grid nodes (the paper's M = LUT1(x, q), eq. (1)) with
//      per-node standard errors and coverage flags (>= coverage_min_samples
//      samples within one node spacing); uncovered nodes are extrapolated.
//   4. LUT2 q_u(x) with S(x, q_u) = 0 and LUT3 x(q, M) with S(x, q) = M by
//      per-node Newton solves on S (ident/lut_inversion.h).
//   5. Round trip: |S(LUT3(q, M), q) - M| with LUT3 evaluated the way the
//      device does (controllers::Evaluate, cubic) on nodes and cell centres.
//
// Units: SI inside (m, rad, N·m); files are written in mm, deg, N·m by
// ident/lut_io.h.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "controllers/lut.h"
#include "datasets/sweep.h"
#include "ident/bspline_surface.h"
#include "ident/lut_surface_fit.h"

namespace ankletune::ident {

enum class BranchExport { kMean = 0, kLoading = 1, kUnloading = 2 };

struct LutFitOptions {
  // Control points per axis of S, which is also LUT1's node grid (x = motor
  // position, y = ankle angle). <= controllers::kLutMaxNodes.
  int grid_x = 24;
  int grid_y = 24;
  // LUT2 nodes (over the motor range) and LUT3 nodes (angle x moment);
  // 0 = same as grid_x / grid_y.
  int lut2_nodes = 0;
  int lut3_angle_nodes = 0;
  int lut3_moment_nodes = 0;
  // Domain; NaN = the data's extent.
  double motor_min_m = std::numeric_limits<double>::quiet_NaN();
  double motor_max_m = std::numeric_limits<double>::quiet_NaN();
  double angle_min_rad = std::numeric_limits<double>::quiet_NaN();
  double angle_max_rad = std::numeric_limits<double>::quiet_NaN();
  RobustLoss robust = RobustLoss::kHuber;
  std::vector<double> smoothness_weights = SurfaceFitOptions{}.smoothness_weights;
  double fixed_smoothness_weight = -1.0;  // >= 0 skips cross-validation
  int cv_folds = 5;
  BranchExport branch_export = BranchExport::kMean;
  // Samples within one node spacing (both axes) for a LUT1 node to count as
  // covered by data.
  int coverage_min_samples = 5;
  // Fewer valid samples than this many per control point is an error.
  double min_samples_per_control_point = 2.0;
  // A covered node whose unconstrained dS/dx is below -tolerance * the median
  // slope means the data are not monotone in x (LUT3 impossible): an error.
  double non_monotone_tolerance = 0.05;
  int max_iterations = 50;
  int num_threads = 2;
  bool verbose = false;  // Ceres per-iteration summaries to stdout
  uint64_t seed = 1;
  std::function<void(const std::string&)> progress;

  bool IsValid(std::string* error) const;
};

struct LutFitReport {
  size_t n_samples = 0;        // valid samples used
  size_t n_nan_rows = 0;       // skipped
  size_t n_outliers = 0;
  double rms_nm = 0.0;         // inlier residual RMS of the exported surface
  double mae_nm = 0.0;
  double cv_rms_nm = 0.0;
  double smoothness_weight = 0.0;
  std::vector<CvPoint> cv_curve;
  double robust_scale_nm = 0.0;
  double min_dM_dx_nm_per_m = 0.0;  // over the covered LUT1 nodes and cell centres
  bool has_branches = false;
  size_t n_loading = 0, n_unloading = 0;
  double hysteresis_gap_nm = 0.0;      // mean of S_loading - S_unloading (covered nodes)
  double hysteresis_gap_max_nm = 0.0;  // max |S_loading - S_unloading|
  double inversion_max_err_nm = 0.0;   // max |S(LUT3(q, M), q) - M|, LUT3 in range
  double lut3_node_max_err_nm = 0.0;   // same at the LUT3 nodes only
  double lut2_max_err_nm = 0.0;        // max |S(x, LUT2(x))|
  size_t n_covered_nodes = 0;
  int ceres_iterations = 0;
  double fit_time_s = 0.0;
  std::string robust_loss;
  std::string ceres_report;
};

struct LutInput {
  std::string path;
  std::string fnv1a64;  // hash of the file's bytes; empty when not a file
  size_t rows = 0;
};

struct LutFitResult {
  BsplineSurface surface;                 // the exported surface
  std::vector<BsplineSurface> branches;   // {loading, unloading} when fitted apart
  controllers::Lut2d lut1{};              // moment_nm(motor_position_m, ankle_angle_rad)
  controllers::Lut1d lut2{};              // ankle_angle_rad(motor_position_m) at M = 0
  controllers::Lut2d lut3{};              // motor_position_m(ankle_angle_rad, moment_nm)
  std::vector<float> lut1_std_err_nm;     // per LUT1 node, same layout as values
  std::vector<uint8_t> lut1_covered;      // 1 = data nearby
  std::vector<uint8_t> lut2_extrapolated; // 1 = root outside the angle domain
  std::vector<uint8_t> lut3_extrapolated; // 1 = solution outside the motor domain
  std::vector<LutInput> inputs;
  LutFitReport report;
};

// Throws datasets::InputError naming the cause: too few samples for the grid,
// a domain of zero width, data that make S non-monotone in x, bad options.
LutFitResult FitLut(const std::vector<datasets::CalibrationSweep>& sweeps,
                    const LutFitOptions& options);

}  // namespace ankletune::ident
