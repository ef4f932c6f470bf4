// Statistics of the fresh-seed re-measurement, and the fresh seeds.
//
// Per setting: the mean of its per-seed costs and the standard error
// SE = s/√n (s the sample standard deviation, n − 1 in the denominator).
// Tuned vs a reference, paired over the common fresh seeds (the same seed
// drives the same walker noise under both settings): d_i = J_tuned,i −
// J_ref,i, mean d̄, SE = s_d/√n, two-sided paired t-test
//   t = d̄ / SE,   p = 2·(1 − F_{t, n−1}(|t|))
// with F the Student-t CDF (Boost.Math). n < 2 gives no SE and p = NaN.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json_fwd.hpp>

namespace ankletune::tuning {

struct MeanSe {
  double mean = 0.0;
  double se = 0.0;      // NaN when n < 2
  int n = 0;
};

// Throws std::invalid_argument if `values` is empty.
MeanSe MeanAndStandardError(const std::vector<double>& values);

struct PairedDifference {
  double mean = 0.0;    // mean of a_i − b_i
  double se = 0.0;
  double t = 0.0;
  double p = 1.0;       // two-sided
  int n = 0;
};

// Throws std::invalid_argument if the sizes differ or are 0.
PairedDifference PairedTTest(const std::vector<double>& a, const std::vector<double>& b);

// "beats AC20 by 0.050 ± 0.025 (p = 0.10, 6 seeds)" for a negative
// difference (lower cost is better), "loses to …" for a positive one.
std::string DescribeDifference(const std::string& reference, const PairedDifference& d);

// `count` distinct seeds drawn from `key` (SplitMix64), none in the range
// the tuning seeds use ([1000, 1000 + 2^20)).
std::vector<uint64_t> DrawFreshSeeds(uint64_t key, int count);

// result.json's block for one terrain: {"cost": {name: {mean, se, n}},
// "tuned_minus": {name: {mean, se, t, p, n}}, "test", "summary": [...]}
// from per-seed costs (same seeds, same order, for every setting); the
// first entry is the tuned set.
nlohmann::json FreshSeedStatisticsJson(
    const std::vector<std::pair<std::string, std::vector<double>>>& per_seed_costs);

}  // namespace ankletune::tuning
