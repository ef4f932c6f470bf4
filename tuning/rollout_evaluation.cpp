#include "tuning/rollout_evaluation.h"

#include <cmath>
#include <exception>
#include <stdexcept>

namespace ankletune::tuning {

std::vector<Evaluation> EvaluateRolloutBatch(const std::vector<std::vector<double>>& xs,
                                             const std::vector<uint64_t>& seeds,
                                             const RolloutPlan& plan, RolloutPool& pool,
                                             EvaluationStore* store, int* reused,
                                             const EvaluationDone& done) {
  std::vector<Evaluation> out(xs.size());
  int n_reused = 0;
  std::vector<RolloutTask> tasks;
  std::vector<size_t> owner;           // task -> index in xs
  std::vector<size_t> first_task(xs.size(), 0), task_count(xs.size(), 0);
  for (size_t i = 0; i < xs.size(); ++i) {
    if (store != nullptr) {
      if (auto found = store->Find(xs[i], seeds)) {
        out[i] = *found;
        ++n_reused;
        continue;
      }
    }
    const std::vector<RolloutTask> mine = plan.tasks(xs[i], seeds);
    first_task[i] = tasks.size();
    task_count[i] = mine.size();
    for (const auto& t : mine) {
      tasks.push_back(t);
      owner.push_back(i);
    }
  }
  if (reused != nullptr) *reused = n_reused;

  std::vector<RolloutOutcome> outcomes(tasks.size());
  std::vector<size_t> missing = task_count;
  auto finish = [&](size_t i) {
    const std::vector<RolloutOutcome> mine(
        outcomes.begin() + static_cast<long>(first_task[i]),
        outcomes.begin() + static_cast<long>(first_task[i] + task_count[i]));
    Evaluation e;
    std::string error;
    for (const auto& o : mine) {
      if (!o.error.empty()) {
        error = o.error;
        break;
      }
    }
    if (error.empty()) {
      try {
        e = plan.combine(xs[i], mine);
      } catch (const std::exception& ex) {
        error = ex.what();
      }
    }
    if (!error.empty()) {
      e = Evaluation{};
      e.ok = false;
      e.error = error;
    }
    e.x = xs[i];
    e.seeds = seeds;
    if (e.ok && !std::isfinite(e.cost)) {
      e.ok = false;
      e.error = "cost is not finite";
    }
    if (store != nullptr) store->Record(e);
    out[i] = e;
    if (done) done(out[i]);
  };
  pool.Run(tasks, [&](size_t k, const RolloutOutcome& o) {
    outcomes[k] = o;
    if (--missing[owner[k]] == 0) finish(owner[k]);
  });
  return out;
}

std::vector<GaitMetrics> RunRollouts(const std::vector<RolloutTask>& tasks, RolloutPool& pool) {
  std::vector<GaitMetrics> out(tasks.size());
  std::string error;
  pool.Run(tasks, [&](size_t k, const RolloutOutcome& o) {
    if (!o.error.empty() && error.empty()) error = o.error;
    out[k] = o.metrics;
  });
  if (!error.empty()) throw std::runtime_error("rollout failed: " + error);
  return out;
}

}  // namespace ankletune::tuning
