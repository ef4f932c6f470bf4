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
  // An evaluation in progress: its rollout seeds so far and their outcomes.
  struct Pending {
    size_t index;
    std::vector<uint64_t> seeds;
    std::vector<RolloutOutcome> outcomes;
    size_t missing = 0;
  };
  std::vector<Pending> round;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (store != nullptr) {
      if (auto found = store->Find(xs[i], seeds)) {
        out[i] = *found;
        ++n_reused;
        continue;
      }
    }
    round.push_back({i, {}, {}, 0});
  }
  if (reused != nullptr) *reused = n_reused;

  // Combines a pending evaluation; true when it is final (recorded).
  auto finish = [&](Pending& p) {
    const size_t i = p.index;
    Evaluation e;
    std::string error;
    for (const auto& o : p.outcomes) {
      if (!o.error.empty()) {
        error = o.error;
        break;
      }
    }
    if (error.empty()) {
      try {
        e = plan.combine(xs[i], p.seeds, p.outcomes);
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
    if (e.ok && plan.more_seeds) {
      const std::vector<uint64_t> more = plan.more_seeds(e, p.seeds);
      if (!more.empty()) {
        p.seeds.insert(p.seeds.end(), more.begin(), more.end());
        return false;
      }
    }
    if (store != nullptr) store->Record(e);
    out[i] = e;
    if (done) done(out[i]);
    return true;
  };

  // Rounds: every evaluation's first seeds at once, then the added seeds of
  // those whose noise is still too high.
  std::vector<uint64_t> first = plan.seeds;
  for (auto& p : round) p.seeds = first;
  while (!round.empty()) {
    std::vector<RolloutTask> tasks;
    std::vector<std::pair<size_t, size_t>> slot;   // task -> (pending, outcome index)
    for (size_t k = 0; k < round.size(); ++k) {
      Pending& p = round[k];
      const std::vector<RolloutTask> all = plan.tasks(xs[p.index], p.seeds);
      const size_t have = p.outcomes.size();
      p.outcomes.resize(all.size());
      p.missing = all.size() - have;
      for (size_t t = have; t < all.size(); ++t) {
        tasks.push_back(all[t]);
        slot.emplace_back(k, t);
      }
    }
    std::vector<bool> final_(round.size(), false);
    pool.Run(tasks, [&](size_t t, const RolloutOutcome& o) {
      Pending& p = round[slot[t].first];
      p.outcomes[slot[t].second] = o;
      if (--p.missing == 0) final_[slot[t].first] = finish(p);
    });
    std::vector<Pending> next;
    for (size_t k = 0; k < round.size(); ++k) {
      if (!final_[k]) next.push_back(std::move(round[k]));
    }
    round = std::move(next);
  }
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
