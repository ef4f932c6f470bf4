// Gait cycles (strides) from consecutive ipsilateral foot strikes, their
// sanity checks, and time normalisation to 0-100 % of the cycle.
//
// A stride runs from a foot strike to the next foot strike of the same foot.
// It is excluded, with a reason, when: it is among the first drop_first
// strides (transients; the paper drops 25 of 200; with drop_first_auto only
// as many as leave `keep`, see DropFirstFor), its duration is outside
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
  // drop_first becomes an upper bound: of n detected strides only
  // min(drop_first, n - keep) are dropped (0 when n <= keep). The paper's 25
  // transients come out of 200 strides to leave its 175; a 60 s trial of 43
  // strides has no 175 to protect, and dropping 25 of them would leave too
  // few for anything. Off by default: library callers get exactly drop_first.
  bool drop_first_auto = false;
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

// Strides dropped as transients out of `detected` (see drop_first_auto).
size_t DropFirstFor(size_t detected, const StrideOptions& options);

// Number kept and a sentence such as "120 strides kept, 175 asked"
// (empty when the full count was kept); drop_note says how many were dropped
// when drop_first_auto dropped fewer than drop_first (else empty).
struct StrideReport {
  size_t total = 0, kept = 0, asked = 0;
  size_t dropped_first = 0;
  std::string reduction;
  std::string drop_note;
};
StrideReport Summarise(const std::vector<Stride>& strides, const StrideOptions& options);

// One foot's ground contacts (stance phases): each foot strike to the first
// toe-off of the same foot after it, when that toe-off comes before the
// foot's next strike. A strike without one (the record ends, or the toe-off
// was not detected) is no contact: its stance is incomplete and a margin of
// stability over part of a stance would understate MOS_AP.
struct FootContact {
  datasets::Side side = datasets::Side::kLeft;
  double strike_s = 0.0;
  double toe_off_s = 0.0;
};
std::vector<FootContact> FootContacts(const GaitEvents& events, datasets::Side side);

// x(t) linearly interpolated at n_points equally spaced times from start_s to
// end_s inclusive (0 %, 1 %, ..., 100 % for 101). NaN where not covered or
// where a neighbouring sample is NaN. A point within SameSampleTolerance_s
// (gait/signal.h) of a stamp takes that sample (covered, and no NaN from the
// neighbour beyond it).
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
