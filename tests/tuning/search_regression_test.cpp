// Regression guard of the search on the walker-shaped synthetic problems
// (tuning/synthetic_problems.h), scored against their known optima: the
// median regret at 40 rollouts (one seed per evaluation, σ 0.05 hash noise,
// 10 noise streams, the streams of bench/tuning_optimiser_comparison_bench)
// may not grow more than 20 % above the figure recorded here, and no
// returned point may fall. The full comparison with NLopt and CMA-ES, 20
// streams and three budgets, is in BENCHMARKS.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "tuning/synthetic_problems.h"
#include "tuning/trust_region.h"

namespace ankletune::tuning {
namespace {

constexpr int kStreams = 10;
constexpr double kAllowedGrowth = 1.2;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

std::vector<double> RunStreams(const SyntheticProblem& p, const SyntheticNoiseOptions& noise,
                               int budget, int* falls) {
  std::vector<double> regrets;
  const CostFunction cost = MakeProblemCost(p, noise);
  TrustRegionOptions o;
  o.max_evaluations = budget;
  for (int s = 0; s < kStreams; ++s) {
    EvaluationStore store;
    const TrustRegionResult r =
        MinimizeNoisyCost(p.space, cost, {1000u + static_cast<uint64_t>(s)}, {}, o, &store);
    regrets.push_back(Regret(p, r.x));
    if (p.infeasible(p.space.ToUnit(r.x))) ++*falls;
  }
  return regrets;
}

// Medians measured with this search (hash noise, σ 0.05, 40 rollouts, 10
// streams); before its noise-averaging geometry and the 1 + 2n first design
// they were valley2 0.0117, bowl3 0.0059, bound3 0.0059, cliff3 0.0160,
// valley5 0.0167 (each more than 1.2 times the record).
const std::map<std::string, double> kRecordedMedianRegret = {
    {"valley2", 0.003485}, {"bowl3", 0.001693}, {"bound3", 0.004252},
    {"cliff3", 0.003057},  {"valley5", 0.0122}};

TEST(SearchRegressionTest, MedianRegretAt40RolloutsHoldsItsRecord) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    int falls = 0;
    const double median = Median(RunStreams(p, SyntheticNoiseOptions{}, 40, &falls));
    const double record = kRecordedMedianRegret.at(p.name);
    EXPECT_LE(median, kAllowedGrowth * record) << p.name << ": median regret " << median;
    EXPECT_EQ(falls, 0) << p.name;
  }
}

// Smooth noise (correlated over 0.2 of the range, as a simulator's common
// random numbers make it) at 80 rollouts: the returned point never falls
// (before the halfway planes and the span of the feasible evaluations bounded
// the answer, 2 of these 10 fell).
TEST(SearchRegressionTest, ReturnedPointNeverFallsUnderSmoothNoise) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    if (p.name != "cliff3") continue;
    SyntheticNoiseOptions noise;
    noise.correlation = 0.2;
    for (int budget : {80}) {
      int falls = 0;
      RunStreams(p, noise, budget, &falls);
      EXPECT_EQ(falls, 0) << budget << " rollouts";
    }
  }
}

}  // namespace
}  // namespace ankletune::tuning
