// Time delay τ from the first local minimum of the average mutual information.
//
// The paper chooses τ per velocity signal with the AMI algorithm of Kantz &
// Schreiber ("Nonlinear Time Series Analysis", 2004, §9.2), a histogram
// estimator as TISEAN's `mutual`:
//   I(τ) = Σ_ij p_ij(τ) · ln( p_ij(τ) / (p_i(τ) · p_j(τ)) )   [nats]
// over a bins × bins partition of [min x, max x]; p_ij(τ) is the fraction of
// pairs (x(n), x(n + τ)), n = 0 … N − τ − 1, in cell (i, j), and p_i, p_j its
// marginals over the same pairs. τ = the smallest lag ≥ 1 with
// I(τ − 1) > I(τ) ≤ I(τ + 1).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ankletune::gait {

struct AmiOptions {
  int bins = 16;         // TISEAN's default partition
  size_t max_lag = 0;    // 0: search up to N/4
  bool IsValid(std::string* error) const;
};

// I(0) … I(max_lag). Throws datasets::InputError on NaN, a constant series or
// max_lag ≥ N.
std::vector<double> AverageMutualInformation(const std::vector<double>& x, size_t max_lag,
                                             int bins);

struct AmiDelay {
  size_t delay = 0;
  std::vector<double> ami;  // I(0) … I(delay + 1): as far as the search went
};

// Computes I(τ) lag by lag and stops one past the first local minimum.
// Throws InputError if there is none up to the maximum lag.
AmiDelay FirstMinimumDelay(const std::vector<double>& x, const AmiOptions& options);

}  // namespace ankletune::gait
