// A noisy cost with a known optimum, for tests, demos and `source =
// "synthetic"` jobs:
//
//   f(x) = Σ_i a_i z_i² + ρ z_0 z_1 + σ ε(x, seeds),   z_i = (x_i − x*_i) / range_i
//
// ε is a standard normal drawn from a generator seeded by (x, seeds), so an
// evaluation is deterministic (checkpoint/resume) yet noisy across points,
// the worst case for finite differences. The minimum is x* when
// 4 a_0 a_1 > ρ².
#pragma once

#include <vector>

#include "tuning/evaluation.h"

namespace ankletune::tuning {

struct SyntheticCostOptions {
  std::vector<double> optimum;      // x*
  std::vector<double> range;        // range_i (e.g. upper − lower)
  std::vector<double> curvature;    // a_i > 0
  double cross = 0.0;               // ρ
  double noise_sd = 0.0;            // σ
};

CostFunction MakeSyntheticCost(const SyntheticCostOptions& options);

}  // namespace ankletune::tuning
