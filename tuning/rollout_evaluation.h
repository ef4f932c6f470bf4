// Evaluations computed rollout by rollout: each evaluation (a parameter
// vector with its seeds) becomes one task per (terrain, seed), every task of
// a batch goes to the pool at once — so one evaluation's seeds run on
// different workers at the same time — and an evaluation is combined and
// checkpointed as soon as its last task is back.
//
// The combination reads the outcomes in task order, never in finishing
// order, so the result is the same bit for bit on any pool.
#pragma once

#include <functional>
#include <vector>

#include "tuning/evaluation.h"
#include "tuning/rollout_pool.h"

namespace ankletune::tuning {

struct RolloutPlan {
  // The rollout seeds every evaluation starts with (the store's seeds, the
  // evaluation's key, may carry more: a salt).
  std::vector<uint64_t> seeds;
  // The tasks of one evaluation at x over `seeds`, seed-major (all tasks of
  // seeds[0] first), so more seeds append tasks.
  std::function<std::vector<RolloutTask>(const std::vector<double>& x,
                                         const std::vector<uint64_t>& seeds)>
      tasks;
  // Its Evaluation from the outcomes of those tasks (same order); called
  // only when no task failed.
  std::function<Evaluation(const std::vector<double>& x, const std::vector<uint64_t>& seeds,
                           const std::vector<RolloutOutcome>& outcomes)>
      combine;
  // Noise-adaptive seeds: given a combined evaluation, the seeds to add
  // (none: it is final). A function of the evaluation only, so every pool
  // adds the same seeds.
  std::function<std::vector<uint64_t>(const Evaluation& e, const std::vector<uint64_t>& seeds)>
      more_seeds;
};

using EvaluationDone = std::function<void(const Evaluation&)>;

// EvaluateBatch's contract (finished points from the store, the others
// recorded as they complete, results in the order of `xs`; a failed rollout
// makes a failed evaluation carrying its message). `done` is called once
// per evaluation computed here, after it is recorded.
std::vector<Evaluation> EvaluateRolloutBatch(const std::vector<std::vector<double>>& xs,
                                             const std::vector<uint64_t>& seeds,
                                             const RolloutPlan& plan, RolloutPool& pool,
                                             EvaluationStore* store, int* reused,
                                             const EvaluationDone& done = {});

// Per-task metrics of `tasks` on the pool; throws std::runtime_error with
// the first failed task's message.
std::vector<GaitMetrics> RunRollouts(const std::vector<RolloutTask>& tasks, RolloutPool& pool);

}  // namespace ankletune::tuning
