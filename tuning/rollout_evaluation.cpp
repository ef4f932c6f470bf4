#include "tuning/rollout_evaluation.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include "tuning/fresh_seed_stats.h"

namespace ankletune::tuning {
namespace {

// An evaluation in progress: its rollout seeds so far and their outcomes.
struct Pending {
  size_t index;
  std::vector<uint64_t> seeds;
  std::vector<RolloutOutcome> outcomes;
  size_t missing = 0;
  Evaluation e;
};

// The tasks that `p`'s seeds add to what it has, appended to `tasks`; the
// outcome slots grow to match.
void AddTasks(const RolloutPlan& plan, const std::vector<double>& x, Pending& p, size_t k,
              std::vector<RolloutTask>* tasks, std::vector<std::pair<size_t, size_t>>* slot) {
  const std::vector<RolloutTask> all = plan.tasks(x, p.seeds);
  const size_t have = p.outcomes.size();
  p.outcomes.resize(all.size());
  p.missing = all.size() - have;
  for (size_t t = have; t < all.size(); ++t) {
    tasks->push_back(all[t]);
    slot->emplace_back(k, t);
  }
}

// The evaluation from a pending one's outcomes (a failed rollout or combine
// makes a failed evaluation carrying the message).
Evaluation Combine(const RolloutPlan& plan, const std::vector<double>& x,
                   const std::vector<uint64_t>& key_seeds, const Pending& p) {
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
      e = plan.combine(x, p.seeds, p.outcomes);
    } catch (const std::exception& ex) {
      error = ex.what();
    }
  }
  if (!error.empty()) {
    e = Evaluation{};
    e.ok = false;
    e.error = error;
  }
  e.x = x;
  e.seeds = key_seeds;
  if (e.ok && !std::isfinite(e.cost)) {
    e.ok = false;
    e.error = "cost is not finite";
  }
  return e;
}

bool Pairable(const Evaluation& e) { return e.ok && !e.infeasible && !e.seed_costs.empty(); }

}  // namespace

double PairedDifferenceSe(const std::vector<double>& a, const std::vector<double>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n < 2) return std::numeric_limits<double>::infinity();
  std::vector<double> d(n);
  for (size_t k = 0; k < n; ++k) d[k] = a[k] - b[k];
  return MeanAndStandardError(d).se;
}

void UpdateIncumbent(const std::vector<Evaluation>& batch, Evaluation* incumbent) {
  for (const Evaluation& e : batch) {
    if (!Pairable(e)) continue;
    if (!Pairable(*incumbent) || e.cost < incumbent->cost) *incumbent = e;
  }
}

std::vector<Evaluation> EvaluateRolloutBatch(const std::vector<std::vector<double>>& xs,
                                             const std::vector<uint64_t>& seeds,
                                             const RolloutPlan& plan, RolloutPool& pool,
                                             EvaluationStore* store, int* reused,
                                             const EvaluationDone& done, Evaluation* incumbent) {
  std::vector<Evaluation> out(xs.size());
  std::vector<bool> found(xs.size(), false);
  int n_reused = 0;
  std::vector<Pending> round;
  for (size_t i = 0; i < xs.size(); ++i) {
    if (store != nullptr) {
      if (auto f = store->Find(xs[i], seeds)) {
        out[i] = *f;
        found[i] = true;
        ++n_reused;
        continue;
      }
    }
    round.push_back({i, plan.seeds, {}, 0, {}});
  }
  if (reused != nullptr) *reused = n_reused;
  auto record = [&](Pending& p) {
    if (store != nullptr) store->Record(p.e);
    out[p.index] = p.e;
    if (done) done(out[p.index]);
  };

  // Runs the tasks of round[k] for every k in `which` (plus `extra`), calling
  // `complete(k)` as soon as round[k] has all its outcomes.
  auto run_round = [&](const std::vector<size_t>& which, const std::function<void(size_t)>& complete,
                       std::vector<RolloutTask> extra = {},
                       std::vector<RolloutOutcome>* extra_out = nullptr) {
    std::vector<RolloutTask> tasks;
    std::vector<std::pair<size_t, size_t>> slot;   // task -> (pending, outcome index)
    for (size_t k : which) AddTasks(plan, xs[round[k].index], round[k], k, &tasks, &slot);
    const size_t first_extra = tasks.size();
    tasks.insert(tasks.end(), extra.begin(), extra.end());
    if (extra_out != nullptr) extra_out->assign(extra.size(), RolloutOutcome{});
    pool.Run(tasks, [&](size_t t, const RolloutOutcome& o) {
      if (t >= first_extra) {
        (*extra_out)[t - first_extra] = o;
        return;
      }
      Pending& p = round[slot[t].first];
      p.outcomes[slot[t].second] = o;
      if (--p.missing == 0 && complete) complete(slot[t].first);
    });
  };
  std::vector<size_t> all(round.size());
  for (size_t k = 0; k < round.size(); ++k) all[k] = k;

  const RolloutPlan::AdaptiveSeeds& a = plan.adaptive;
  if (a.step <= 0) {
    // Fixed seeds: each evaluation recorded as soon as its last rollout is back.
    run_round(all, [&](size_t k) {
      round[k].e = Combine(plan, xs[round[k].index], seeds, round[k]);
      record(round[k]);
    });
    return out;
  }

  run_round(all, {});
  for (auto& p : round) p.e = Combine(plan, xs[p.index], seeds, p);
  // The incumbent: the caller's, else the batch's first point (from the
  // store or computed here); extensions of a recorded one stay local.
  Evaluation local;
  Evaluation* outside = nullptr;
  int inside = -1;   // index into `round`
  if (incumbent != nullptr && Pairable(*incumbent)) {
    outside = incumbent;
  } else if (!xs.empty() && found[0]) {
    local = out[0];
    outside = &local;
  } else if (!round.empty() && round[0].index == 0) {
    inside = 0;
  }
  for (;;) {
    const Evaluation* inc = outside != nullptr ? outside : inside >= 0 ? &round[inside].e : nullptr;
    if (inc == nullptr || !Pairable(*inc)) break;
    const std::vector<double>& inc_costs = inc->seed_costs;
    size_t inc_need = inc_costs.size();
    std::vector<size_t> extend;
    for (size_t k = 0; k < round.size(); ++k) {
      Pending& p = round[k];
      if (static_cast<int>(k) == inside || !p.e.ok || p.e.infeasible) continue;
      const double se = PairedDifferenceSe(p.e.seed_costs, inc_costs);
      if (std::isfinite(se)) p.e.metrics["difference_se"] = se;
      const size_t have = p.seeds.size();
      if (se <= a.difference_se || have >= static_cast<size_t>(a.max)) continue;
      const size_t target = std::min(have + static_cast<size_t>(a.step), static_cast<size_t>(a.max));
      const std::vector<uint64_t> more = a.next_seeds(have, target - have);
      p.seeds.insert(p.seeds.end(), more.begin(), more.end());
      extend.push_back(k);
      inc_need = std::max(inc_need, target);
    }
    if (extend.empty()) break;
    std::vector<RolloutTask> extra;
    std::vector<uint64_t> extra_seeds;
    if (inc_need > inc_costs.size()) {
      const std::vector<uint64_t> more = a.next_seeds(inc_costs.size(), inc_need - inc_costs.size());
      if (inside >= 0) {
        round[inside].seeds.insert(round[inside].seeds.end(), more.begin(), more.end());
        extend.push_back(static_cast<size_t>(inside));
      } else {
        extra_seeds = more;
        extra = plan.tasks(outside->x, more);
      }
    }
    std::vector<RolloutOutcome> extra_out;
    run_round(extend, {}, extra, &extra_out);
    for (size_t k : extend) round[k].e = Combine(plan, xs[round[k].index], seeds, round[k]);
    if (!extra.empty()) {
      Pending top{0, extra_seeds, extra_out, 0, {}};
      const Evaluation t = Combine(plan, outside->x, seeds, top);
      // A top-up that fails (or falls) leaves nothing to pair with.
      if (!Pairable(t)) break;
      outside->seed_costs.insert(outside->seed_costs.end(), t.seed_costs.begin(), t.seed_costs.end());
    }
  }
  for (auto& p : round) record(p);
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
