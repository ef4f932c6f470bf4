// Regression guard of the search on the walker-shaped synthetic problems
// (tuning/synthetic_problems.h), scored against their known optima: the
// median regret at 40 rollouts (one seed per evaluation, σ 0.05 hash noise,
// the first 7 noise streams of bench/tuning_optimiser_comparison_bench,
// seed key 23) may not grow more than 20 % above the figure recorded here,
// and no returned point may fall. 35 runs of 40 evaluations: seconds. The
// full comparison with NLopt and CMA-ES, 20 streams and three budgets, is in
// BENCHMARKS.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "tuning/synthetic_problems.h"
#include "tuning/trust_region.h"
#include "tuning/tuning_seeds.h"

namespace ankletune::tuning {
namespace {

constexpr int kStreams = 7;
constexpr double kAllowedGrowth = 1.2;
constexpr uint64_t kSeedKey = 23;  // the bench's default --seed-key

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// Stream s evaluates every point on the same `seeds` seeds, 64 s … of the
// key's list (the bench's StreamSeeds), with budget / seeds evaluations.
std::vector<double> RunStreams(const SyntheticProblem& p, const SyntheticNoiseOptions& noise,
                               int budget, int seeds, int* falls) {
  std::vector<double> regrets;
  const CostFunction cost = MakeProblemCost(p, noise);
  TrustRegionOptions o;
  o.max_evaluations = budget / seeds;
  for (int s = 0; s < kStreams; ++s) {
    EvaluationStore store;
    const TrustRegionResult r =
        MinimizeNoisyCost(p.space, cost, DrawTuningSeeds(kSeedKey, seeds, 64 * s), {}, o, &store);
    regrets.push_back(Regret(p, r.x));
    if (p.infeasible(p.space.ToUnit(r.x))) ++*falls;
  }
  return regrets;
}

// Medians of this search (hash noise, σ 0.05, 40 rollouts, streams 0-6;
// the same runs as BENCHMARKS.md's table; its final answer's model chosen
// among the quadratic, the diagonal-Hessian quadratic and the cubic by
// Schwarz's criterion). Measured against them: the search whose final model
// is always the quadratic gives valley2 0.004061, bowl3 0.001122, bound3
// 0.001357, cliff3 0.004917, valley5 0.007147 (bound3 1.27×, valley5 1.47×
// the record: fails); with min_radius 0.01 as well, 0.0055, 0.0022, 0.0034,
// 0.0114, 0.0172; the search before its noise-averaging geometry and 1 + 2n
// first design gives 0.0116, 0.0078, 0.0080, 0.0232 (one answer fell),
// 0.0095, and one answer under smooth noise below fell. Each fails here.
// (bowl3's record rose from 0.001122: on these 7 streams the diagonal model
// lands farther; over 20 streams its median is 0.0016 either way.)
const std::map<std::string, double> kRecordedMedianRegret = {
    {"valley2", 0.004058}, {"bowl3", 0.001944}, {"bound3", 0.001067},
    {"cliff3", 0.004856},  {"valley5", 0.004871}};

TEST(SearchRegressionTest, MedianRegretAt40RolloutsHoldsItsRecord) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    int falls = 0;
    const double median = Median(RunStreams(p, SyntheticNoiseOptions{}, 40, 1, &falls));
    const double record = kRecordedMedianRegret.at(p.name);
    EXPECT_LE(median, kAllowedGrowth * record) << p.name << ": median regret " << median;
    EXPECT_EQ(falls, 0) << p.name;
  }
}

// The curved valley under smooth noise at 80 rollouts as the bench spends
// them (4 seeds × 20 evaluations, streams 0-6): the final answer's model
// takes the cubic terms there, which remove the quadratic's offset from the
// valley floor (u1 0.47-0.48 against 0.45). Recorded: the median of this
// search over the 7 streams. Measured against it, the search whose final
// model is always the quadratic gives 0.005144 (5.3× the record), and the
// cubic without its ridge, taken from 5 rollouts per coefficient, 0.001885
// (1.9×): both fail here.
constexpr double kRecordedValleySmooth80 = 0.000978;

TEST(SearchRegressionTest, CurvedValleyUnderSmoothNoiseAt80RolloutsHoldsItsRecord) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    if (p.name != "valley2") continue;
    SyntheticNoiseOptions noise;
    noise.correlation = 0.2;
    int falls = 0;
    const double median = Median(RunStreams(p, noise, 80, 4, &falls));
    EXPECT_LE(median, kAllowedGrowth * kRecordedValleySmooth80) << "median regret " << median;
    EXPECT_EQ(falls, 0);
  }
}

// Smooth noise (correlated over 0.2 of the range, as a simulator's common
// random numbers make it) at 80 rollouts as the bench spends them (4 seeds ×
// 20 evaluations) on the problem with the fall cliff: the returned point
// never falls (before the halfway planes and the span of the feasible
// evaluations bounded the answer, 2 of 10 fell).
TEST(SearchRegressionTest, ReturnedPointNeverFallsUnderSmoothNoise) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    if (p.name != "cliff3") continue;
    SyntheticNoiseOptions noise;
    noise.correlation = 0.2;
    for (int seeds : {1, 4}) {
      int falls = 0;
      RunStreams(p, noise, 20 * seeds, seeds, &falls);
      EXPECT_EQ(falls, 0) << seeds << " seeds per evaluation";
    }
  }
}

}  // namespace
}  // namespace ankletune::tuning
