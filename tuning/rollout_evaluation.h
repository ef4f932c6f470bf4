// Evaluations computed rollout by rollout: each evaluation (a parameter
// vector with its seeds) becomes one task per (terrain, seed), every task of
// a batch goes to the pool at once — so one evaluation's seeds run on
// different workers at the same time — and an evaluation is combined and
// checkpointed as soon as its last task is back.
//
// The combination reads the outcomes in task order, never in finishing
// order, so the result is the same bit for bit on any pool.
//
// Noise-adaptive seeds (RolloutPlan::adaptive) are decided on the paired
// difference to the incumbent I (the best evaluation of earlier batches; in
// the first batch, its first point): a candidate C over the n seeds both
// have gets `step` more seeds while
//
//   SE(d) = sd(d_1 … d_n) / √n  >  difference_se,   d_k = cost_k(C) − cost_k(I)
//
// and n < max, and I is topped up to the same seeds, so the pair stays
// paired (common random numbers cancel what the two share; only the noise
// of the difference is averaged away). Decisions are taken between rounds,
// on complete evaluations only, and depend only on the first n per-seed
// costs of I: any pool, and a resumed run, takes the same. An adaptive
// batch is recorded at its end, in the order of `xs`.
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
  // only when no task failed. It sets seed_costs (one cost per seed, each a
  // function of that seed's outcomes only).
  std::function<Evaluation(const std::vector<double>& x, const std::vector<uint64_t>& seeds,
                           const std::vector<RolloutOutcome>& outcomes)>
      combine;
  // Noise-adaptive seeds (off while step == 0).
  struct AdaptiveSeeds {
    int step = 0;                 // seeds added per round
    int max = 0;                  // most seeds an evaluation takes
    double difference_se = 0.0;   // threshold on SE(d)
    // The `count` rollout seeds after the first `have` (continuing `seeds`).
    std::function<std::vector<uint64_t>(size_t have, size_t count)> next_seeds;
  } adaptive;
};

using EvaluationDone = std::function<void(const Evaluation&)>;

// EvaluateBatch's contract (finished points from the store, the others
// recorded as they complete, results in the order of `xs`; a failed rollout
// makes a failed evaluation carrying its message). `done` is called once
// per evaluation computed here, after it is recorded.
// `incumbent` (adaptive seeds only; may be null): in, the best evaluation
// of earlier batches (none: empty seed_costs); its seed_costs are extended
// here when a candidate needs more common seeds (never recorded: a resumed
// run recomputes the same values). UpdateIncumbent moves it on.
std::vector<Evaluation> EvaluateRolloutBatch(const std::vector<std::vector<double>>& xs,
                                             const std::vector<uint64_t>& seeds,
                                             const RolloutPlan& plan, RolloutPool& pool,
                                             EvaluationStore* store, int* reused,
                                             const EvaluationDone& done = {},
                                             Evaluation* incumbent = nullptr);

// The incumbent after a batch: the lowest cost among it and the batch's
// feasible evaluations that carry per-seed costs (ties keep the earlier).
void UpdateIncumbent(const std::vector<Evaluation>& batch, Evaluation* incumbent);

// SE of the paired difference a_k − b_k over the first min(|a|, |b|)
// entries; +inf below two.
double PairedDifferenceSe(const std::vector<double>& a, const std::vector<double>& b);

// Per-task metrics of `tasks` on the pool; throws std::runtime_error with
// the first failed task's message.
std::vector<GaitMetrics> RunRollouts(const std::vector<RolloutTask>& tasks, RolloutPool& pool);

}  // namespace ankletune::tuning
