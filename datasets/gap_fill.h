// Filling marker gaps (occlusions) without inventing long stretches of data.
//
// A gap is a run of frames where a marker is missing (any of x, y, z NaN).
// A gap of at most max_gap_frames frames with recorded samples on both sides
// is filled by cubic (Lagrange) interpolation in time through the two
// nearest recorded frames before and the two after it, looked for within
// max_gap_frames frames of the gap (one per side when only one exists there,
// giving a lower degree); a cubic trajectory is reproduced exactly. Support
// frames are always recorded ones, never values filled a moment earlier. Longer gaps, and gaps touching the start or end of the recording,
// stay NaN and are reported so later analysis can exclude the strides they
// touch. Nothing is ever zero-filled or extrapolated.
//
//   GapReport report = FillMarkerGaps(&session.markers);   // default 10 frames
//   for (const MarkerGap& g : report.left) ...             // exclude strides
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "datasets/session.h"

namespace ankletune::datasets {

struct GapFillOptions {
  size_t max_gap_frames = 10;
};

// Fills in place every marker of `markers`; returns what was filled and left.
GapReport FillMarkerGaps(MarkerSet* markers, const GapFillOptions& options = {});

// The same on one scalar series sampled at `time_s` (same length): fills NaN
// runs in `values` in place. `name` goes into the reported gaps.
GapReport FillGaps(const std::vector<double>& time_s, std::vector<double>* values,
                   const std::string& name, const GapFillOptions& options = {});

// The runs of missing frames of one marker, in order.
std::vector<MarkerGap> FindGaps(const MarkerTrajectory& marker,
                                const std::vector<double>& time_s);

}  // namespace ankletune::datasets
