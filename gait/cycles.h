// Gait cycles (strides) from consecutive ipsilateral foot strikes, their
// sanity checks, and time normalisation to 0-100 % of the cycle.
//
// A stride runs from a foot strike to the next foot strike of the same foot.
// It is excluded, with a reason, when: it is among the first drop_first
// strides (transients; the paper drops 25 of 200), its duration is outside
// [min_stride_s, max_stride_s] or deviates from the median stride by more
// than max_relative_deviation, the contralateral foot does not strike exactly
// once inside it (alternation L/R), no ipsilateral toe-off lies inside it, or
// it touches a marker gap left unfilled. Of the remaining strides the first
// keep are kept; fewer than asked is reported (StrideReport::reduction),
// never hidden. Stance is the first stance_fraction (60 %) of the cycle as
// in the paper; the detected toe-off is reported alongside.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "datasets/session.h"
#include "gait/events.h"

namespace ankletune::gait {

struct Stride {
  datasets::Side side = datasets::Side::kLeft;
  double start_s = 0.0;
  double end_s = 0.0;
  double toe_off_s = datasets::kNaN;  // NaN if none detected inside
  bool kept = false;
  std::string exclusion_reason;       // empty when kept
  double duration_s() const { return end_s - start_s; }
};

struct StrideOptions {
  size_t drop_first = 25;
  size_t keep = 175;
  double min_stride_s = 0.6;
  double max_stride_s = 3.0;
  double max_relative_deviation = 0.3;  // |T - median| / median
  double stance_fraction = 0.6;
  bool require_alternation = true;
  bool require_toe_off = true;
  // Time intervals [first, second] with unfilled marker gaps; strides
  // overlapping one are excluded.
  std::vector<std::pair<double, double>> gap_intervals_s;
  bool IsValid(std::string* error) const;
};

std::vector<Stride> SegmentStrides(const GaitEvents& events, datasets::Side side,
                                   const StrideOptions& options = {});

// Number kept and a sentence such as "120 strides kept, 175 asked"
// (empty when the full count was kept).
struct StrideReport {
  size_t total = 0, kept = 0, asked = 0;
  std::string reduction;
};
StrideReport Summarise(const std::vector<Stride>& strides, const StrideOptions& options);

// x(t) linearly interpolated at n_points equally spaced times from start_s to
// end_s inclusive (0 %, 1 %, ..., 100 % for 101). NaN where not covered or
// where a neighbouring sample is NaN.
std::vector<double> NormaliseCycle(const std::vector<double>& t, const std::vector<double>& x,
                                   double start_s, double end_s, size_t n_points = 101);

// Mean and sample standard deviation across cycles, point by point,
// ignoring NaN (NaN where no cycle has a value).
struct MeanCurve {
  std::vector<double> mean, sd;
  size_t n = 0;
};
MeanCurve MeanAcross(const std::vector<std::vector<double>>& cycles);

}  // namespace ankletune::gait
