// Maximum Lyapunov exponents of one time-normalised series (gait/stride_normalise.h), and of the
// paper's overlapping windows.
//
// Chains the steps of the paper's Methods ("Maximum Lyapunov Exponents"):
// τ from the first AMI minimum (gait/ami.h) unless fixed, d from false
// nearest neighbours (gait/fnn.h) unless fixed, Rosenstein's divergence curve
// (gait/rosenstein.h), λ_S = slope over 0-1 stride, λ_L over 4-10 strides.
// Windows: 25 overlapping windows of 150 strides (step 1 stride) out of 175
// (Bruijn et al. 2009); τ and d are chosen once per trial on the strides the
// windows cover (or per window, WindowOptions::embedding_per_window); λ
// reported as mean ± SD over windows.
//
// Example:
//   LyapunovOptions o;            // 100 samples/stride, auto τ and d
//   LyapunovResult r = ComputeLyapunov(velocity_15000, o);
//   r.lambda_s, r.lambda_l        // 1/stride
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "gait/ami.h"
#include "gait/fnn.h"
#include "gait/statistics.h"

namespace ankletune::gait {

struct LyapunovOptions {
  double samples_per_stride = 100.0;
  std::optional<size_t> delay;  // unset: first AMI minimum
  std::optional<size_t> dim;    // unset: FNN
  AmiOptions ami;
  FnnOptions fnn;
  double tracked_strides = 10.0;
  // Theiler window |j − k| > exclusion; unset: one stride. 0 is a window
  // of 0 (any other sample may be the neighbour).
  std::optional<size_t> exclusion_samples;
  double short_from = 0.0, short_to = 1.0;  // strides
  double long_from = 4.0, long_to = 10.0;
  bool IsValid(std::string* error) const;
};

struct LyapunovResult {
  size_t delay = 0;
  size_t dim = 0;
  bool delay_auto = true;
  bool dim_auto = true;
  double lambda_s = 0.0;  // 1/stride
  double lambda_l = 0.0;
  size_t n_points = 0;    // samples of the input series
  size_t n_pairs = 0;
  std::vector<double> divergence;  // y(i), one value per sample offset
  std::vector<double> ami;         // I(0 … τ + 1) when τ was searched
  std::vector<double> fnn_fraction;
};

// Throws datasets::InputError on bad options, NaN/inf, constant series or a
// series too short for the fit ranges.
LyapunovResult ComputeLyapunov(const std::vector<double>& x, const LyapunovOptions& options);

struct WindowOptions {
  size_t window_strides = 150;
  size_t n_windows = 25;
  size_t step_strides = 1;
  // With fewer strides than one full window, one window of all the strides
  // is analysed if there are at least this many; below that it is an error.
  // 20 strides = 2000 samples at 100 per stride: twice the 10 tracked
  // strides, so about half the points still serve as references.
  size_t min_window_strides = 20;
  unsigned threads = 2;
  // false (default): τ and d are chosen once per trial, on all the strides
  // the windows cover, and every window embeds with them (windows stay
  // comparable, and AMI/FNN run once instead of 25 times); true: each window
  // chooses its own.
  bool embedding_per_window = false;
  bool IsValid(std::string* error) const;
  size_t strides_needed() const { return window_strides + (n_windows - 1) * step_strides; }
};

// A least-squares line over a range of the divergence curve.
struct RangeFit {
  double from_strides = 0.0, to_strides = 0.0;
  double slope = 0.0;      // 1/stride
  double intercept = 0.0;  // ln distance at 0 strides
};

// The trial's divergence curve: mean and sample SD over the windows of
// y(i) at every sample offset i (time_strides = i / samples_per_stride,
// 0 … tracked strides), and the least-squares lines over the λ_S and λ_L
// ranges fitted to the mean curve. A least-squares slope is linear in the
// data, so the mean curve's slopes equal the windows' mean λ_S and λ_L.
// NaN where a window's curve is not finite (no pair with distance > 0 at
// that offset).
struct DivergenceSummary {
  std::vector<double> time_strides, mean_ln_distance, sd_ln_distance;
  RangeFit short_fit, long_fit;
};

struct WindowedLyapunov {
  std::vector<LyapunovResult> windows;   // successful windows, in order
  std::vector<size_t> window_start_stride;
  std::vector<std::string> skipped;      // "window 3 (strides 3-152): reason"
  size_t window_strides = 0;             // as used (may be reduced)
  size_t n_strides = 0;                  // strides in the input
  std::string reduction;                 // empty, or why fewer/shorter windows
  MeanSd delay, dim, lambda_s, lambda_l;
  std::vector<double> ami, fnn_fraction;  // of the per-trial choice, if searched
  DivergenceSummary divergence;           // over the successful windows
};

// `x` holds n_strides × samples_per_stride samples (time-normalised). Uses
// the last strides_needed() strides when there are more (the first ones hold
// the start-up transient), fewer windows when there are fewer, and one
// shorter window below one full window. A window that fails (NaN inside,
// constant) is listed in `skipped`; throws InputError if none succeeds.
WindowedLyapunov ComputeWindowedLyapunov(const std::vector<double>& x, size_t n_strides,
                                         const LyapunovOptions& options,
                                         const WindowOptions& windows);

}  // namespace ankletune::gait
