// A noisy cost with a known optimum, for tests, demos and `source =
// "synthetic"` jobs:
//
//   f(x) = Σ_i a_i z_i² + ρ z_0 z_1 + σ ε(z, seeds),   z_i = (x_i − x*_i) / range_i
//
// ε has unit variance and is a deterministic function of (x, seeds), so an
// evaluation can be checkpointed and resumed. Two kinds (SyntheticNoise):
//   - correlation = 0: ε is a standard normal drawn from a generator seeded
//     by the bits of x and the seed, independent between points however
//     close: the worst case for finite differences.
//   - correlation = ℓ > 0: ε is a stationary Gaussian random field in z with
//     covariance exp(−‖z − z'‖² / (2ℓ²)), one field per seed (random Fourier
//     features, Rahimi & Recht 2007: ε = √(2/K) Σ_k cos(ω_kᵀ z + φ_k),
//     ω_k ~ N(0, I/ℓ²), φ_k ~ U(0, 2π), K = 128). Points closer than ℓ
//     share most of their noise, as a simulator's common random numbers do.
// With several seeds ε is the mean of the per-seed draws (variance
// 1/seeds), as a cost averaged over rollouts.
// The minimum is x* when 4 a_0 a_1 > ρ².
#pragma once

#include <cstdint>
#include <vector>

#include "tuning/evaluation.h"

namespace ankletune::tuning {

struct SyntheticCostOptions {
  std::vector<double> optimum;      // x*
  std::vector<double> range;        // range_i (e.g. upper − lower)
  std::vector<double> curvature;    // a_i > 0
  double cross = 0.0;               // ρ
  double noise_sd = 0.0;            // σ
  double noise_correlation = 0.0;   // ℓ as a fraction of the range; 0: independent
};

// The mean over `seeds` of one unit-variance draw per seed at z (see above).
double SyntheticNoise(const std::vector<double>& z, const std::vector<uint64_t>& seeds,
                      double correlation);

CostFunction MakeSyntheticCost(const SyntheticCostOptions& options);

}  // namespace ankletune::tuning
