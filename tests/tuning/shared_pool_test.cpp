// Several runs on one pool (shared_pool.h): their batches merge into the
// pool's runs, each run gets its own outcomes; and a trust region asked for
// 8 candidates per iteration proposes 8 (trust_region.h).
#include "tuning/shared_pool.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "tuning/trust_region.h"

namespace ankletune::tuning {
namespace {

// Runs tasks in order on the calling thread and records each Run's terrains.
class RecordingPool final : public RolloutPool {
 public:
  void Run(const std::vector<RolloutTask>& tasks, const OutcomeCallback& done) override {
    std::string terrains;
    for (const auto& t : tasks) terrains += t.terrain;
    runs.push_back(terrains);
    for (size_t i = 0; i < tasks.size(); ++i) {
      RolloutOutcome o;
      o.metrics["v"] = 10.0 * static_cast<double>(tasks[i].seed) + (tasks[i].terrain == "a" ? 1 : 2);
      done(i, o);
    }
  }
  int width() const override { return 4; }
  std::string Describe() const override { return "recording"; }
  std::vector<std::string> runs;
};

// Three batches of two tasks; checks every outcome against 10·seed + code.
std::function<void(RolloutPool&)> Client(const std::string& terrain, double code, int* checked) {
  return [terrain, code, checked](RolloutPool& pool) {
    for (uint64_t batch = 0; batch < 3; ++batch) {
      std::vector<RolloutTask> tasks = {{{}, terrain, 2 * batch}, {{}, terrain, 2 * batch + 1}};
      pool.Run(tasks, [&](size_t i, const RolloutOutcome& o) {
        EXPECT_EQ(o.metrics.at("v"), 10.0 * static_cast<double>(tasks[i].seed) + code);
        ++*checked;
      });
    }
  };
}

TEST(SharedPool, TheBatchesOfTwoRunsInterleaveOnOnePool) {
  RecordingPool pool;
  int checked_a = 0, checked_b = 0;
  RunOnSharedPool(pool, {Client("a", 1, &checked_a), Client("b", 2, &checked_b)});
  EXPECT_EQ(checked_a, 6);
  EXPECT_EQ(checked_b, 6);
  // One after the other would be six runs of one terrain each.
  EXPECT_EQ(pool.runs, (std::vector<std::string>{"aabb", "aabb", "aabb"}));
}

TEST(SharedPool, BackgroundTasksFillTheRunsUpToTheWidth) {
  RecordingPool pool;   // width 4
  int checked_a = 0, checked_c = 0;
  auto background = [&](RolloutPool& p) {
    std::vector<RolloutTask> tasks;
    for (uint64_t s = 0; s < 5; ++s) tasks.push_back({{}, "c", s});
    p.Run(tasks, [&](size_t i, const RolloutOutcome& o) {
      EXPECT_EQ(o.metrics.at("v"), 10.0 * static_cast<double>(i) + 2);
      ++checked_c;
    });
  };
  RunOnSharedPool(pool, {Client("a", 1, &checked_a)}, {background});
  EXPECT_EQ(checked_a, 6);
  EXPECT_EQ(checked_c, 5);
  // Each run of two search tasks takes two background ones: 4 = the width.
  EXPECT_EQ(pool.runs, (std::vector<std::string>{"aacc", "aacc", "aac"}));
}

TEST(SharedPool, AFailingRunEndsTheOthersAndItsErrorIsRethrown) {
  RecordingPool pool;
  int checked = 0;
  auto failing = [](RolloutPool& p) {
    p.Run({{{}, "b", 0}}, [](size_t, const RolloutOutcome&) {});
    throw std::runtime_error("terrain b failed");
  };
  try {
    RunOnSharedPool(pool, {Client("a", 1, &checked), failing});
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "terrain b failed");
  }
  EXPECT_LT(checked, 6);
}

TEST(SharedPool, EightParallelCandidatesAreEightPointsPerIteration) {
  ParameterSpace space{{"a", "b"}, {0, 0}, {1, 1}, {0.2, 0.2}};
  std::vector<size_t> sizes;
  TrustRegionOptions o;
  o.max_evaluations = 5 + 8 * 4;   // the 1 + 2n design, then four iterations
  o.extra_points_per_iteration = 7;
  o.batch = [&](const std::vector<std::vector<double>>& xs, const std::vector<uint64_t>&,
                EvaluationStore*, int* reused) {
    sizes.push_back(xs.size());
    *reused = 0;
    std::vector<Evaluation> out;
    for (const auto& x : xs) {
      Evaluation e;
      e.x = x;
      e.cost = std::pow(x[0] - 0.7, 2) + std::pow(x[1] - 0.6, 2);
      out.push_back(e);
    }
    return out;
  };
  const CostFunction unused = [](const std::vector<double>&, const std::vector<uint64_t>&) {
    return Evaluation{};
  };
  MinimizeNoisyCost(space, unused, {1}, {}, o, nullptr);
  EXPECT_EQ(sizes, (std::vector<size_t>{5, 8, 8, 8, 8}));
}

}  // namespace
}  // namespace ankletune::tuning
