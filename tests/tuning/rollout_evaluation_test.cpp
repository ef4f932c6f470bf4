// Noise-adaptive seeds decided on the paired cost difference to the
// incumbent (rollout_evaluation.h), on a cost whose noise is known in
// closed form:
//
//   cost_k(a, b) = a + 10·z_k + b·w_k,   w_k = +1 for even seeds, −1 for odd
//
// z_k is common to every point (it cancels in a difference) and large, so
// each evaluation's own standard error is large; the difference of two
// points has d_k = Δa + Δb·w_k, and over an even number n of seeds
// SE(d) = |Δb| · √(n/(n−1)) / √n = |Δb| / √(n − 1).
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>

#include "tuning/rollout_evaluation.h"
#include "tuning/rollout_pool.h"

namespace {
using namespace ankletune::tuning;

double Z(uint64_t seed) { return static_cast<double>((seed * 2654435761u) % 1000u) / 1000.0 - 0.5; }
double W(uint64_t seed) { return seed % 2 == 0 ? 1.0 : -1.0; }
double Cost(double a, double b, uint64_t seed) { return a + 10.0 * Z(seed) + b * W(seed); }

RolloutPlan Plan() {
  RolloutPlan plan;
  plan.seeds = {0, 1};
  plan.tasks = [](const std::vector<double>& x, const std::vector<uint64_t>& seeds) {
    std::vector<RolloutTask> t;
    for (uint64_t s : seeds) {
      ControllerSetting c;
      c.k_d_nm_per_deg = x[0];
      c.feedback_gain_k = x[1];
      t.push_back({c, "flat", s});
    }
    return t;
  };
  plan.combine = [](const std::vector<double>&, const std::vector<uint64_t>&,
                    const std::vector<RolloutOutcome>& outcomes) {
    Evaluation e;
    double sum = 0.0;
    for (const auto& o : outcomes) {
      e.seed_costs.push_back(o.metrics.at("c"));
      sum += e.seed_costs.back();
    }
    e.cost = sum / static_cast<double>(outcomes.size());
    return e;
  };
  plan.adaptive.step = 2;
  plan.adaptive.max = 40;
  plan.adaptive.difference_se = 0.11;
  plan.adaptive.next_seeds = [](size_t have, size_t count) {
    std::vector<uint64_t> s;
    for (size_t i = 0; i < count; ++i) s.push_back(have + i);
    return s;
  };
  return plan;
}

struct Counted {
  std::atomic<int> rollouts{0};
  RolloutFunction Function() {
    return [this](const ControllerSetting& c, const std::string&, uint64_t seed) {
      ++rollouts;
      return GaitMetrics{{"c", Cost(c.k_d_nm_per_deg, c.feedback_gain_k, seed)}};
    };
  }
};

TEST(RolloutEvaluation, AdaptiveSeedsStopWhenThePairedDifferenceIsResolved) {
  const RolloutPlan plan = Plan();
  // The first point is the incumbent of a first batch; Δb = 0.05, 0.5, 2.
  const std::vector<std::vector<double>> xs = {{0, 0}, {1, 0.05}, {1, 0.5}, {1, 2.0}};
  std::vector<Evaluation> reference;
  for (int threads : {1, 3}) {
    Counted counted;
    auto pool = MakeThreadPool(counted.Function(), threads);
    const std::vector<Evaluation> out =
        EvaluateRolloutBatch(xs, plan.seeds, plan, *pool, nullptr, nullptr);
    // SE = Δb/√(n−1) ≤ 0.11: n = 2 for 0.05; n − 1 ≥ (0.5/0.11)² = 20.7,
    // so n = 22; 2/√39 > 0.11, so the cap of 40; the incumbent follows the
    // largest.
    ASSERT_EQ(out.size(), 4u);
    EXPECT_EQ(out[0].seed_costs.size(), 40u);
    EXPECT_EQ(out[1].seed_costs.size(), 2u);
    EXPECT_EQ(out[2].seed_costs.size(), 22u);
    EXPECT_EQ(out[3].seed_costs.size(), 40u);
    EXPECT_EQ(counted.rollouts.load(), 40 + 2 + 22 + 40);
    EXPECT_FALSE(out[0].metrics.count("difference_se"));
    EXPECT_NEAR(out[1].metrics.at("difference_se"), 0.05, 1e-12);
    EXPECT_NEAR(out[2].metrics.at("difference_se"), 0.5 / std::sqrt(21.0), 1e-12);
    EXPECT_NEAR(out[3].metrics.at("difference_se"), 2.0 / std::sqrt(39.0), 1e-12);
    for (size_t i = 0; i < xs.size(); ++i) {
      for (size_t k = 0; k < out[i].seed_costs.size(); ++k) {
        EXPECT_NEAR(out[i].seed_costs[k], Cost(xs[i][0], xs[i][1], k), 1e-12);
      }
    }
    if (reference.empty()) {
      reference = out;
    } else {
      for (size_t i = 0; i < xs.size(); ++i) EXPECT_EQ(out[i].seed_costs, reference[i].seed_costs);
    }
  }
}

TEST(RolloutEvaluation, AnIncumbentOfAnEarlierBatchIsToppedUpToTheCandidatesSeeds) {
  const RolloutPlan plan = Plan();
  Evaluation incumbent;
  incumbent.x = {0, 0};
  incumbent.seed_costs = {Cost(0, 0, 0), Cost(0, 0, 1)};
  incumbent.cost = 0.5 * (incumbent.seed_costs[0] + incumbent.seed_costs[1]);
  Counted counted;
  auto pool = MakeThreadPool(counted.Function(), 2);
  const std::vector<Evaluation> out =
      EvaluateRolloutBatch({{2, 0.5}}, plan.seeds, plan, *pool, nullptr, nullptr, {}, &incumbent);
  EXPECT_EQ(out[0].seed_costs.size(), 22u);
  // 22 candidate rollouts, 20 more for the incumbent.
  EXPECT_EQ(counted.rollouts.load(), 42);
  ASSERT_EQ(incumbent.seed_costs.size(), 22u);
  for (size_t k = 0; k < 22; ++k) EXPECT_NEAR(incumbent.seed_costs[k], Cost(0, 0, k), 1e-12);

  // The incumbent moves to a lower cost; ties and infeasible points do not.
  Evaluation lower = out[0];
  lower.cost = incumbent.cost - 1.0;
  Evaluation fell = lower;
  fell.cost -= 1.0;
  fell.infeasible = true;
  UpdateIncumbent({fell, lower}, &incumbent);
  EXPECT_EQ(incumbent.x, lower.x);
  EXPECT_EQ(incumbent.cost, lower.cost);
}

}  // namespace
