// One simulated rollout for the tuner: sim::Simulate with the candidate
// controller on a terrain and seed, then the same analysis a lab trial gets
// (gait::AnalyzeSession with ident's quasi-stiffness), reduced to
// GaitMetrics (stability_cost.h) plus what the simulation knows directly:
// fell, peak motor power, ankle angle range.
#pragma once

#include "tuning/tune_job.h"

namespace ankletune::tuning {

// The fewest recorded strides whose analysis gives every metric `weights`
// reads: after what the shared stride rule drops as transients
// (gait/stride_rule.h), the Lyapunov exponents need
// WindowOptions::min_window_strides consecutive kept strides and the margins
// min_kept_strides; one more for the last stride, which the recording may
// end inside.
int MinRolloutStrides(const StabilityWeights& weights);

// Subject, speed and strides come from the job; terrain "rigid" or kN/m.
RolloutFunction MakeSimulatedRollout(const TuneJob& job);

}  // namespace ankletune::tuning
