// The stability measures of one analysed session: CoM and pendulum length,
// margins of stability per side, maximum Lyapunov exponents per direction.
//
// Runs the paper's "Stability Measures" (Methods) on what gait/analysis.h
// already computed (preprocessed signals, events, strides):
//   com       eqs. 1-2 on the filtered pelvis markers (4th order 5 Hz), l from
//             the prosthetic heel at the prosthetic side's kept foot strikes;
//   mos       eqs. 6-10 per kept cycle and side on the force-mat clock
//             (gait/mos.h), XcoM resampled onto it;
//   lyapunov  CoM from the unfiltered pelvis markers, 2nd-order 10 Hz
//             low-pass, first difference, time-normalised over the longest
//             run of consecutive kept prosthetic-side strides (K strides →
//             K·samples_per_stride points, gait/stride_normalise.h; by default
//             the whole run uniformly, as the paper), then 25 windows of 150
//             strides (gait/lyapunov.h), τ and d chosen once per trial and
//             direction. With the whole run resampled, a window is 15 000
//             points holding 150 strides on average; its ends fall within the
//             run's drift of a foot strike (a fraction of a stride).
// Each part that cannot be computed (no force mat, a missing marker, too few
// strides) carries an "error" field instead of numbers; the others still run.
//
// analysis.json fields (stable; gait/README.md):
//   com.l_m, com.n_strikes, com.heel_marker
//   mos.{left,right}.{ml_mm,ap_mm,ml_signed_mm}.{mean,sd,values}, .n_cycles,
//       .skipped, .lateral_sign
//   lyapunov.samples_per_stride, lyapunov.strides, lyapunov.time_normalisation
//   lyapunov.{ml,ap,vt}.{delay,dim,lambda_s,lambda_l}.{mean,sd},
//       .windows[{start_stride,delay,dim,lambda_s,lambda_l,n_pairs}],
//       .divergence.{time_strides,mean_ln_distance,sd_ln_distance}[],
//       .divergence.{short_fit,long_fit}.{from_strides,to_strides,slope,intercept},
//       .n_windows, .window_strides, .reduction, .skipped,
//       .dimension_sensitivity.{delay, dims[], lambda_s[], lambda_l[],
//           max_relative_change_s, max_relative_change_l}  (when asked:
//           λ at d − 1, d, d + 1; relative change = max |λ(d±1) − λ(d)| / |λ(d)|)
//   lyapunov.embedding_fixed  true when τ and d were given (per direction)
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "gait/analysis.h"
#include "gait/lyapunov.h"
#include "gait/mos.h"
#include "gait/stride_normalise.h"

namespace ankletune::gait {

struct StabilityOptions {
  LyapunovOptions lyapunov;   // samples_per_stride = 100 by default
  WindowOptions windows;      // 25 windows of 150 strides
  TimeNormalisation time_normalisation = TimeNormalisation::kRun;
  bool compute_lyapunov = true;
  // Per direction (ml, ap, vt): τ and d fixed for this trial (a comparison
  // fixing one embedding for all trials of a subject); unset = lyapunov's.
  std::array<std::optional<size_t>, 3> delay_per_direction, dim_per_direction;
  // λ at d − 1 and d + 1 (τ fixed at the trial's), beside λ at the chosen d:
  // how much the exponents hang on FNN's choice. Two more windowed runs per
  // direction; `analyze` asks for it, the tuning loop does not.
  bool dimension_sensitivity = false;
  bool IsValid(std::string* error) const;
};

inline constexpr std::array<const char*, 3> kDirectionNames = {"ml", "ap", "vt"};

// λ over the same windows with the embedding dimension one below and one
// above the chosen d (τ unchanged): dims {d − 1, d, d + 1} (d − 1 left out
// when d = 1), λ_S and λ_L mean over windows at each.
struct DimensionSensitivity {
  size_t delay = 0;
  std::vector<size_t> dims;
  std::vector<double> lambda_s, lambda_l;
  std::vector<std::string> errors;  // "" where computed
};

struct DirectionLyapunov {
  std::optional<WindowedLyapunov> result;
  std::optional<DimensionSensitivity> sensitivity;
  std::string error;  // set when result is empty
};

struct StabilityResult {
  std::optional<double> l_m;
  size_t l_strikes = 0;
  std::string heel_marker;
  std::string com_error;
  std::array<std::optional<SideMargins>, 2> mos;  // 0 left, 1 right
  std::string mos_error;
  std::array<DirectionLyapunov, 3> lyapunov;      // ml, ap, vt
  size_t lyapunov_strides = 0;
  std::string lyapunov_error;                     // for all three directions
};

StabilityResult ComputeStability(const SessionAnalysis& analysis,
                                 const StabilityOptions& options = {});

// {"com": …, "mos": …, "lyapunov": …} as documented above.
nlohmann::json StabilityJson(const StabilityResult& result, const StabilityOptions& options = {});

// Margins in metres as analysis.json writes them: {mean, sd, values} in mm
// (mean and sd null when there are none).
nlohmann::json MarginValuesJson(const std::vector<double>& values_m);

// ComputeStability + StabilityJson merged into an analysis.json object.
void AppendStability(const SessionAnalysis& analysis, nlohmann::json* analysis_json,
                     const StabilityOptions& options = {});

}  // namespace ankletune::gait
