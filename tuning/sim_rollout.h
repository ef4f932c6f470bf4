// One simulated rollout for the tuner: sim::Simulate with the candidate
// controller on a terrain and seed, then the same analysis a lab trial gets
// (gait::AnalyzeSession with ident's quasi-stiffness), reduced to
// GaitMetrics (stability_cost.h) plus what the simulation knows directly:
// fell, peak motor power, ankle angle range.
#pragma once

#include "tuning/tune_job.h"

namespace ankletune::tuning {

// Subject, speed and strides come from the job; terrain "rigid" or kN/m.
RolloutFunction MakeSimulatedRollout(const TuneJob& job);

}  // namespace ankletune::tuning
