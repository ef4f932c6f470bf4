// The bundled example session (datasets/example/session_example/) and the
// large sessions the read benchmark uses, made by one small kinematic
// generator: treadmill walking at 0.65 m/s with a 1.47 s stride (the
// paper's figures), pelvis markers swaying at the stride frequency (ML) and
// twice it (AP, VT), heel and toe markers moving back with the belt in
// stance and forward in swing, per-foot CoP and vertical force at 65 Hz, and
// a left-side prosthesis log (tibia controller) at 100 Hz. No physics: it
// only has to look like a recording to the readers; datasets/synth/ has the
// generators with ground truth for the analyses.
//
// Known content, used by tests: foot strikes at lead_in_s + k·stride (left)
// and half a stride later (right), toe-offs 60 % of a stride after each; one
// 5-frame LHEE gap from frame 200 (filled on read) and one 20-frame RTOE gap
// from frame 300 (left as NaN) when with_gaps.
#pragma once

#include <cstddef>

#include "datasets/session.h"

namespace ankletune::datasets {

struct ExampleSessionOptions {
  double duration_s = 6.0;
  double stride_time_s = 1.47;
  double lead_in_s = 0.1;          // time of the first left foot strike
  double speed_m_per_s = 0.65;
  size_t extra_markers = 0;        // markers beyond the 8 roles (M01, M02, ...)
  bool with_gaps = true;
  double marker_noise_mm = 0.2;    // Gaussian, seeded
  unsigned seed = 7;
};

// Frames of the injected gaps (with_gaps).
inline constexpr size_t kExampleShortGapStart = 200;
inline constexpr size_t kExampleShortGapFrames = 5;
inline constexpr size_t kExampleLongGapStart = 300;
inline constexpr size_t kExampleLongGapFrames = 20;

Session MakeExampleSession(const ExampleSessionOptions& options = {});

}  // namespace ankletune::datasets
