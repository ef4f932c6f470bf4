// Rosenstein's divergence curve and the short/long-term exponents fitted to it.
//
// Rosenstein, Collins & De Luca, Physica D 65 (1993) 117, as the paper applies
// it (Methods, "Maximum Lyapunov Exponents", eqs. 3-5, after Terrier &
// Dériaz 2013): in the delay embedding s(n) every reference point j gets its
// nearest neighbour k with |j − k| > exclusion (a temporal window of at least
// one mean stride, so the neighbour lies on another cycle); the pair is
// followed for M samples (10 strides) and
//   y(i) = ⟨ ln ‖s(j + i) − s(k + i)‖ ⟩_j ,  i = 0 … M
// is the divergence curve. Reference points and neighbours are drawn from
// n = 0 … N_s − M − 1 so that every pair is followed for the whole M samples
// (the same pairs enter every y(i)). Pairs whose initial distance is 0
// (repeated points) are dropped; a later zero distance is left out of that
// y(i) only. λ = least-squares slope of y against i / samples_per_stride over
// [from, to] strides (both ends included): λ_S over 0-1 stride, λ_L over
// 4-10 strides, in 1/stride.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "gait/statistics.h"

namespace ankletune::gait {

struct DivergenceOptions {
  size_t dim = 5;
  size_t delay = 10;
  double samples_per_stride = 100.0;
  double tracked_strides = 10.0;
  // |j − k| > exclusion; unset: one stride (round(samples_per_stride)); 0 is
  // a window of 0, never replaced.
  std::optional<size_t> exclusion_samples;
  bool IsValid(std::string* error) const;
  size_t tracked_samples() const;
  size_t exclusion() const;
};

struct DivergenceCurve {
  std::vector<double> mean_log_distance;  // y(i), i = 0 … M
  double samples_per_stride = 100.0;
  size_t n_pairs = 0;             // pairs that entered y(0)
  size_t n_reference_points = 0;  // candidates, before dropping repeats
};

// Throws datasets::InputError on NaN/inf, a constant series, or a series too
// short to embed, exclude and track (message states the sizes needed).
DivergenceCurve RosensteinDivergence(const std::vector<double>& x,
                                     const DivergenceOptions& options);

// The same curve from neighbour pairs found elsewhere (FNN's by-product,
// gait/fnn.h DivergencePairsRequest): k[j] for every reference point j =
// 0 … N − (d − 1)τ − M − 1 of the raw embedding, kNoNeighbour where none.
// Validates x as RosensteinDivergence does; throws InputError if k has the
// wrong size.
DivergenceCurve RosensteinDivergenceFromPairs(const std::vector<double>& x,
                                              const DivergenceOptions& options,
                                              const std::vector<size_t>& k);

// One window of RosensteinDivergenceWindows: its curve, or why it has none.
struct WindowDivergence {
  std::optional<DivergenceCurve> curve;
  std::string error;
};

// The curves of n_windows overlapping windows of x, window w being
// x[w · step_samples, w · step_samples + window_samples): each exactly
// (same pairs, same arithmetic) what RosensteinDivergence gives for that
// window alone, but the neighbour search is shared (one index over the
// union of the windows' reference points, see rosenstein.cpp), which is
// most of the cost when windows overlap as the paper's do. A window that
// fails (NaN, constant, too short) carries its error; then the others are
// computed one by one. Throws InputError on bad options or windows that do
// not fit x.
std::vector<WindowDivergence> RosensteinDivergenceWindows(const std::vector<double>& x,
                                                          const DivergenceOptions& options,
                                                          size_t window_samples,
                                                          size_t step_samples, size_t n_windows,
                                                          unsigned threads = 1);

// Least-squares slope of the curve over [from_strides, to_strides]; throws
// InputError if the range is outside the curve or holds < 2 samples.
double FitDivergenceSlope(const DivergenceCurve& curve, double from_strides,
                          double to_strides);

// The same fit with its intercept (y at 0 strides): the line a plot of the
// curve draws over the range.
LineFit FitDivergenceLine(const DivergenceCurve& curve, double from_strides, double to_strides);

}  // namespace ankletune::gait
