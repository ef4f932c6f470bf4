// Running a tuning job (tune_job.h): per terrain or shared, rollouts over a
// pool, re-measurement on fresh seeds, result.json. The job file's parser
// is tune_job_file.cpp.
#include "tuning/tune_job.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <functional>
#include <cmath>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "ankletune_version.h"
#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "gait/analysis.h"
#include "tuning/fresh_seed_stats.h"
#include "tuning/logged_surrogate.h"
#include "tuning/rollout_evaluation.h"
#include "tuning/rollout_pool.h"
#include "tuning/shared_pool.h"
#include "tuning/synthetic_cost.h"
#include "tuning/tuning_seeds.h"

namespace ankletune::tuning {
namespace fs = std::filesystem;
using datasets::InputError;
using nlohmann::json;

namespace {

// The key the fresh seeds are drawn from: the job's, else its file's hash.
uint64_t FreshSeedKey(const TuneJob& job) {
  if (job.fresh_seed_key_given) return job.fresh_seed_key;
  return job.job_hash.empty() ? 0 : std::stoull(job.job_hash, nullptr, 16);
}

// The key the tuning seeds are drawn from (DrawTuningSeeds): the job's
// [search] seed_key, else the fresh seeds' key; re-measurement uses fresh
// seeds (DrawFreshSeeds), which never meet a tuning seed.
uint64_t TuningSeedKey(const TuneJob& job) {
  return job.seed_key_given ? job.seed_key : FreshSeedKey(job);
}

// Settings re-measured on the fresh seeds of a simulated job: tuned, TC,
// AC10, AC15, AC20.
constexpr int kReferenceCount = 5;

json MetricsJson(const GaitMetrics& m) {
  json j = json::object();
  for (const auto& [k, v] : m) j[k] = v;
  return j;
}

json SettingJson(const ControllerSetting& s) {
  json j;
  j["controller"] = s.admittance ? "admittance" : "tibia";
  if (s.admittance) {
    j["K_d_nm_per_deg"] = s.k_d_nm_per_deg;
    j["K"] = s.feedback_gain_k;
    j["B_d_nms_per_deg"] = s.b_d_nms_per_deg;
    if (s.equilibrium_offset_deg != 0.0) j["equilibrium_offset_deg"] = s.equilibrium_offset_deg;
  }
  return j;
}

}  // namespace

ControllerSetting SettingFromVector(const TuneJob& job, const std::vector<double>& x) {
  ControllerSetting s;
  for (size_t i = 0; i < job.variables.size(); ++i) {
    const std::string& n = job.variables[i].name;
    if (n == "K_d_nm_per_deg") s.k_d_nm_per_deg = x[i];
    if (n == "K") s.feedback_gain_k = x[i];
    if (n == "B_d_nms_per_deg") s.b_d_nms_per_deg = x[i];
    if (n == "equilibrium_offset_deg") s.equilibrium_offset_deg = x[i];
  }
  return s;
}

namespace {

TrustRegionOptions SearchOptions(const TuneJob& job, const TuneRunOptions& opt) {
  TrustRegionOptions tro;
  tro.max_evaluations = job.evaluations;
  tro.wall_time_budget_s = job.wall_time_s;
  tro.threads = opt.threads;
  tro.initial_radius = job.search_initial_radius;
  tro.min_radius = job.search_min_radius;
  tro.extra_points_per_iteration = job.parallel_candidates - 1;
  return tro;
}

ParameterSpace SpaceOf(const TuneJob& job) {
  ParameterSpace s;
  for (const auto& v : job.variables) {
    s.names.push_back(v.name);
    s.lower.push_back(v.lower);
    s.upper.push_back(v.upper);
    s.start.push_back(v.start);
  }
  return s;
}

std::vector<double> VectorOf(const TuneJob& job, const ControllerSetting& s) {
  std::vector<double> x;
  for (const auto& v : job.variables) {
    if (v.name == "K_d_nm_per_deg") x.push_back(s.k_d_nm_per_deg);
    if (v.name == "K") x.push_back(s.feedback_gain_k);
    if (v.name == "B_d_nms_per_deg") x.push_back(s.b_d_nms_per_deg);
    if (v.name == "equilibrium_offset_deg") x.push_back(s.equilibrium_offset_deg);
  }
  return x;
}

// Per-seed metrics of settings on terrains, all in one pool run so every
// worker is busy: out[k][i] for request k and seed i.
struct MeasureRequest {
  ControllerSetting setting;
  std::string terrain;
};
std::vector<std::vector<GaitMetrics>> MeasurePerSeed(RolloutPool& pool,
                                                     const std::vector<MeasureRequest>& requests,
                                                     const std::vector<uint64_t>& seeds) {
  std::vector<RolloutTask> tasks;
  for (const auto& r : requests) {
    for (uint64_t s : seeds) tasks.push_back({r.setting, r.terrain, s});
  }
  const std::vector<GaitMetrics> flat = RunRollouts(tasks, pool);
  std::vector<std::vector<GaitMetrics>> out(requests.size());
  for (size_t k = 0; k < requests.size(); ++k) {
    out[k].assign(flat.begin() + static_cast<long>(k * seeds.size()),
                  flat.begin() + static_cast<long>((k + 1) * seeds.size()));
  }
  return out;
}

// Baseline metrics (TC) per terrain, checkpointed beside the evaluations
// (the store tells baseline records from evaluation records). A baseline
// that lacks a weighted metric stops the job: every cost would read it as 0.
GaitMetrics Baseline(RolloutPool& pool, const TuneRunOptions& opt, const std::string& terrain,
                     const std::vector<uint64_t>& seeds, const std::string& tag,
                     const StabilityWeights& job_weights) {
  const fs::path file = opt.out_dir / "evaluations" / ("baseline_" + tag + "_" + terrain + ".json");
  if (opt.resume && fs::exists(file)) {
    const json j = json::parse(datasets::ReadFile(file));
    return j.at("metrics").get<GaitMetrics>();
  }
  ControllerSetting tc;
  tc.admittance = false;
  const GaitMetrics m = AverageMetrics(MeasurePerSeed(pool, {{tc, terrain}}, seeds).front());
  const std::string missing = MissingWeightedMetrics(m, job_weights);
  if (!missing.empty()) {
    throw InputError("TC baseline on terrain " + terrain + ": weighted metrics not computed (" +
                     missing + "); the cost would read them as 0: give them weight 0 in "
                     "[weights] or simulate more strides");
  }
  json j;
  j["kind"] = "baseline";
  j["terrain"] = terrain;
  j["seeds"] = seeds;
  j["metrics"] = m;
  datasets::WriteFileAtomic(file, j.dump(1));
  return m;
}

std::vector<uint64_t> FreshSeedsOf(const TuneJob& job) {
  return DrawFreshSeeds(FreshSeedKey(job), job.fresh_seeds);
}

// What the runs of a job report, one line per finished evaluation: the
// caller's callback and DIR/progress.json (the latest run's figures at the
// top, every run's under "runs"). Runs on the shared pool report from their
// own threads: one at a time.
class ProgressBoard {
 public:
  explicit ProgressBoard(const TuneRunOptions& opt) : opt_(opt) {}
  void Report(const TuneProgress& p, json j) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (opt_.progress) opt_.progress(p);
    runs_[p.terrain] = j;
    j["runs"] = runs_;
    datasets::WriteFileAtomic(opt_.out_dir / "progress.json", j.dump(1));
  }

 private:
  const TuneRunOptions& opt_;
  std::mutex mutex_;
  json runs_ = json::object();
};

class ProgressReporter {
 public:
  using Clock = std::chrono::steady_clock;
  ProgressReporter(ProgressBoard& board, std::string tag, int budget, int workers,
                   Clock::time_point t0)
      : board_(board), tag_(std::move(tag)), budget_(budget), workers_(workers), t0_(t0) {}

  void Computed(const Evaluation& e) {
    ++done_;
    ++computed_;
    Consider(e);
    Report();
  }
  void Reused(const std::vector<Evaluation>& batch, int reused) {
    done_ += reused;
    for (const auto& e : batch) Consider(e);
  }

 private:
  void Consider(const Evaluation& e) {
    if (e.ok && !e.infeasible && e.cost < best_) {
      best_ = e.cost;
      best_x_ = e.x;
    }
  }
  void Report() {
    TuneProgress p;
    p.terrain = tag_;
    p.workers = workers_;
    p.search.evaluations_done = done_;
    p.search.evaluations_total = budget_;
    p.search.best_cost = best_;
    p.search.current_x = best_x_;
    p.search.elapsed_s = std::chrono::duration<double>(Clock::now() - t0_).count();
    p.eta_s = p.search.elapsed_s / computed_ * std::max(0, budget_ - done_);
    json j;
    j["run"] = tag_;
    j["evaluations_done"] = done_;
    j["evaluations_budget"] = budget_;
    j["best_cost"] = std::isfinite(best_) ? json(best_) : json(nullptr);
    j["elapsed_s"] = p.search.elapsed_s;
    j["eta_s"] = p.eta_s;
    j["workers"] = workers_;
    board_.Report(p, j);
  }

  ProgressBoard& board_;
  std::string tag_;
  int budget_, workers_;
  Clock::time_point t0_;
  int done_ = 0, computed_ = 0;
  double best_ = std::numeric_limits<double>::infinity();
  std::vector<double> best_x_;
};

// The trust region's batches, rollout by rollout over the pool; with
// noise-adaptive seeds, paired with the incumbent carried from batch to
// batch.
BatchEvaluator PoolBatches(const RolloutPlan& plan, RolloutPool& pool, ProgressReporter& progress) {
  auto incumbent = std::make_shared<Evaluation>();
  return [&plan, &pool, &progress, incumbent](const std::vector<std::vector<double>>& xs,
                                              const std::vector<uint64_t>& seeds,
                                              EvaluationStore* store, int* reused) {
    std::vector<Evaluation> out = EvaluateRolloutBatch(
        xs, seeds, plan, pool, store, reused, [&](const Evaluation& e) { progress.Computed(e); },
        incumbent.get());
    UpdateIncumbent(out, incumbent.get());
    progress.Reused(out, *reused);
    return out;
  };
}

// The evaluation's noise: its per-seed costs, the standard error of their
// mean, and how many seeds it took (noise-adaptive seeds).
void RecordSeedNoise(const std::vector<double>& per_seed_cost, Evaluation* e) {
  e->seed_costs = per_seed_cost;
  e->metrics["seeds_used"] = static_cast<double>(per_seed_cost.size());
  const double se = MeanAndStandardError(per_seed_cost).se;
  if (std::isfinite(se)) e->metrics["cost_se"] = se;
}

// Noise-adaptive seeds: seeds_per_evaluation more per round, continuing the
// tuning seeds, while the paired difference to the incumbent is too noisy.
RolloutPlan::AdaptiveSeeds AdaptiveOf(const TuneJob& job) {
  RolloutPlan::AdaptiveSeeds a;
  if (job.adaptive_seeds_max <= job.seeds_per_evaluation) return a;
  a.step = job.seeds_per_evaluation;
  a.max = job.adaptive_seeds_max;
  a.difference_se = job.adaptive_difference_se;
  const uint64_t key = TuningSeedKey(job);
  a.next_seeds = [key](size_t have, size_t count) {
    return DrawTuningSeeds(key, static_cast<int>(count), static_cast<int>(have));
  };
  return a;
}

// Never called: the search evaluates through TrustRegionOptions::batch.
const CostFunction kPoolOnly = [](const std::vector<double>&, const std::vector<uint64_t>&) -> Evaluation {
  throw std::logic_error("tune job: evaluations run on the rollout pool");
};
std::vector<MetricConstraint> ConstraintsOf(const TuneJob& job, const GaitMetrics& tc) {
  // Bounds apply to metrics the gait source reports (the TC baseline shows
  // which); a bound on a metric nobody measures would constrain nothing.
  std::vector<MetricConstraint> c;
  if (job.mos_ml_at_least_tc) {
    for (const char* side : {"left", "right"}) {
      const std::string name = std::string("mos_ml_") + side + "_mm";
      if (tc.count(name)) c.push_back({name, tc.at(name), std::numeric_limits<double>::infinity()});
    }
  }
  if (std::isfinite(job.peak_motor_power_w_max) && tc.count("peak_motor_power_w")) {
    c.push_back({"peak_motor_power_w", -std::numeric_limits<double>::infinity(),
                 job.peak_motor_power_w_max});
  }
  if (std::isfinite(job.ankle_angle_min_deg) && tc.count("ankle_angle_min_deg")) {
    c.push_back({"ankle_angle_min_deg", job.ankle_angle_min_deg,
                 std::numeric_limits<double>::infinity()});
  }
  if (std::isfinite(job.ankle_angle_max_deg) && tc.count("ankle_angle_max_deg")) {
    c.push_back({"ankle_angle_max_deg", -std::numeric_limits<double>::infinity(),
                 job.ankle_angle_max_deg});
  }
  return c;
}

json HistoryJson(const TrustRegionResult& r, const ParameterSpace& space) {
  json h = json::array();
  for (const auto& e : r.evaluations) {
    json j;
    j["index"] = e.index;
    for (size_t i = 0; i < space.names.size(); ++i) j[space.names[i]] = e.x[i];
    j["cost"] = e.ok ? json(e.cost) : json(nullptr);
    j["ok"] = e.ok;
    if (e.infeasible) j["infeasible"] = true;
    if (!e.ok) j["error"] = e.error;
    j["metrics"] = MetricsJson(e.metrics);
    h.push_back(j);
  }
  return h;
}

// What the search itself reports, the same for every source.
void AddSearchOutcome(const TrustRegionResult& r, const ParameterSpace& space, json* run) {
  (*run)["ipopt_status"] = r.ipopt_status;
  (*run)["ipopt_converged"] = r.ipopt_converged;
  (*run)["converged"] = r.converged;
  (*run)["stop_reason"] = r.stop_reason;
  (*run)["evaluations"] = r.evaluations.size();
  (*run)["reused_evaluations"] = r.reused_evaluations;
  (*run)["history"] = HistoryJson(r, space);
}

json OptimumJson(const ParameterSpace& space, const std::vector<double>& x) {
  json j;
  for (size_t i = 0; i < space.names.size(); ++i) j[space.names[i]] = x[i];
  return j;
}

// The terrains of a synthetic job: "synthetic" alone unless the job lists
// terrains.
std::vector<std::string> SyntheticTerrains(const TuneJob& job) {
  return job.terrains_given ? job.terrains : std::vector<std::string>{"synthetic"};
}

// A salt of a run's name, after the rollout seeds in the store's key, so
// that runs never share records.
uint64_t RunSalt(const std::string& tag) {
  uint64_t salt = 0;
  for (char ch : tag) salt = salt * 131 + static_cast<unsigned char>(ch);
  return salt;
}

std::string GroupTag(const std::vector<std::string>& group) {
  std::string tag;
  for (const auto& t : group) tag += (tag.empty() ? "" : "+") + t;
  return tag;
}

// The settings every tuned set is compared with on the fresh seeds: TC and
// the paper's AC10, AC15, AC20 (K = 0.45, no damping, no offset).
std::vector<std::pair<std::string, ControllerSetting>> References(const TuneJob& job,
                                                                  const ParameterSpace& space) {
  std::vector<std::pair<std::string, ControllerSetting>> refs;
  ControllerSetting tcs;
  tcs.admittance = false;
  refs.push_back({"tc", tcs});
  for (double kd : {10.0, 15.0, 20.0}) {
    ControllerSetting ac = SettingFromVector(job, space.start);
    ac.k_d_nm_per_deg = kd;
    ac.feedback_gain_k = 0.45;
    ac.b_d_nms_per_deg = 0.0;
    ac.equilibrium_offset_deg = 0.0;
    refs.push_back({"ac" + std::to_string(static_cast<int>(kd)), ac});
  }
  return refs;
}

// Simulated (or injected) rollouts: one optimisation per terrain, or one
// shared across terrains, then re-measurement on fresh seeds.
json RunRolloutJob(const TuneJob& job, const TuneRunOptions& opt, RolloutPool& job_pool,
                   std::chrono::steady_clock::time_point t0) {
  const ParameterSpace space = SpaceOf(job);
  const std::vector<uint64_t> seeds = DrawTuningSeeds(TuningSeedKey(job), job.seeds_per_evaluation);
  const std::vector<uint64_t> fresh = FreshSeedsOf(job);
  const std::vector<double> u_start = space.ToUnit(space.start);

  std::vector<std::vector<std::string>> groups;
  if (job.share_across_terrains) {
    groups.push_back(job.terrains);
  } else {
    for (const auto& t : job.terrains) groups.push_back({t});
  }
  EvaluationStore store(opt.out_dir, opt.resume);
  ProgressBoard board(opt);
  std::map<std::string, std::vector<std::vector<GaitMetrics>>> reference_runs;
  // One run per group; the runs share the pool, their rollouts interleaved
  // (shared_pool.h). Each run is a function of its group alone.
  auto run_group = [&](const std::vector<std::string>& group, RolloutPool& pool) {
    const std::string tag = GroupTag(group);
    std::map<std::string, GaitMetrics> tc;
    for (const auto& t : group) tc[t] = Baseline(pool, opt, t, seeds, "tuning", job.weights);
    std::vector<MetricConstraint> constraints = ConstraintsOf(job, tc[group.front()]);

    // One task per (terrain, seed); the cost is the sum over the group's
    // terrains, metrics of the first terrain for the constraints
    // (per-terrain runs have a single terrain). The store's seeds carry a
    // salt of the group after the rollout seeds, so groups never collide.
    RolloutPlan plan;
    plan.seeds = seeds;
    plan.tasks = [&job, group](const std::vector<double>& x, const std::vector<uint64_t>& s) {
      std::vector<RolloutTask> tasks;
      const ControllerSetting setting = SettingFromVector(job, x);
      for (uint64_t seed : s) {
        for (const auto& t : group) tasks.push_back({setting, t, seed});
      }
      return tasks;
    };
    plan.combine = [&, group](const std::vector<double>& x, const std::vector<uint64_t>& s,
                              const std::vector<RolloutOutcome>& outcomes) {
      Evaluation e;
      const ControllerSetting setting = SettingFromVector(job, x);
      const std::vector<double> u = space.ToUnit(x);
      double total = 0.0;
      std::vector<double> per_seed_cost(s.size(), 0.0);
      for (size_t ti = 0; ti < group.size(); ++ti) {
        std::vector<GaitMetrics> per_seed;
        for (size_t k = 0; k < s.size(); ++k) {
          per_seed.push_back(outcomes[k * group.size() + ti].metrics);
          const GaitMetrics& one = per_seed.back();
          const auto fell = one.find("fell");
          const std::string missing = MissingWeightedMetrics(one, job.weights);
          if (!(fell != one.end() && fell->second > 0.0) && !missing.empty()) {
            // A metric that cannot be computed is not a zero: the evaluation
            // fails (and bounds the search as a fall does).
            throw std::runtime_error("terrain " + group[ti] + ", seed " + std::to_string(s[k]) +
                                     ": weighted metrics not computed: " + missing);
          }
          per_seed_cost[k] += StabilityCost(per_seed.back(), tc.at(group[ti]), job.weights,
                                            setting.k_d_nm_per_deg, u, u_start);
        }
        for (const GaitMetrics& one : per_seed) {
          const auto fell = one.find("fell");
          if (fell != one.end() && fell->second > 0.0) e.infeasible = true;
        }
        const GaitMetrics m = AverageMetrics(per_seed);
        total += StabilityCost(m, tc.at(group[ti]), job.weights, setting.k_d_nm_per_deg, u, u_start);
        if (ti == 0) e.metrics = m;
      }
      e.cost = total;
      RecordSeedNoise(per_seed_cost, &e);
      return e;
    };
    plan.adaptive = AdaptiveOf(job);
    std::vector<uint64_t> group_seeds = seeds;
    group_seeds.push_back(RunSalt(tag));
    ProgressReporter progress(board, tag, job.evaluations, pool.width(), t0);
    TrustRegionOptions tro = SearchOptions(job, opt);
    tro.batch = PoolBatches(plan, pool, progress);
    const TrustRegionResult r =
        MinimizeNoisyCost(space, kPoolOnly, group_seeds, constraints, tro, &store);

    // Re-measure on fresh seeds: the tuned set here, TC and the paper's AC
    // settings in the background (they need no search: reference_runs).
    std::vector<std::pair<std::string, ControllerSetting>> settings = {
        {"tuned", SettingFromVector(job, r.x)}};
    const auto refs = References(job, space);
    settings.insert(settings.end(), refs.begin(), refs.end());
    std::vector<MeasureRequest> requests;
    for (const auto& t : group) requests.push_back({settings.front().second, t});
    std::vector<std::vector<GaitMetrics>> measured = MeasurePerSeed(pool, requests, fresh);
    // The run's record once the references are measured too.
    return std::function<json()>([=, &reference_runs]() mutable {
      const std::vector<std::vector<GaitMetrics>>& ref_measured = reference_runs.at(tag);
      measured.insert(measured.end(), ref_measured.begin(), ref_measured.end());
      std::map<std::string, GaitMetrics> tc_fresh;
      for (size_t ti = 0; ti < group.size(); ++ti) tc_fresh[group[ti]] = AverageMetrics(measured[group.size() + ti]);
      json costs, metrics, statistics;
      std::map<std::string, std::vector<std::pair<std::string, std::vector<double>>>> per_seed_costs;
      int tuned_falls = 0;
      for (size_t si = 0; si < settings.size(); ++si) {
        const auto& [name, setting] = settings[si];
        const std::vector<double> xs = setting.admittance ? VectorOf(job, setting) : space.start;
        double total = 0.0;
        json per_terrain;
        for (size_t ti = 0; ti < group.size(); ++ti) {
          const std::string& t = group[ti];
          const std::vector<GaitMetrics>& seed_runs = measured[si * group.size() + ti];
          const GaitMetrics m = AverageMetrics(seed_runs);
          const auto fell = m.find("fell");
          if (name == "tuned" && fell != m.end()) {
            tuned_falls += static_cast<int>(std::lround(fell->second * static_cast<double>(fresh.size())));
          }
          total += StabilityCost(m, tc_fresh[t], job.weights, setting.k_d_nm_per_deg,
                                 space.ToUnit(xs), u_start);
          per_terrain[t] = MetricsJson(m);
          // Seed by seed against the tuning seeds' TC baseline, so the TC is
          // re-measured like every other setting.
          std::vector<double> c;
          for (const GaitMetrics& one : seed_runs) {
            c.push_back(StabilityCost(one, tc.at(t), job.weights, setting.k_d_nm_per_deg,
                                      space.ToUnit(xs), u_start));
          }
          per_seed_costs[t].push_back({name, c});
        }
        costs[name] = total;
        metrics[name] = per_terrain;
        metrics[name]["setting"] = SettingJson(setting);
      }
      for (const auto& [t, c] : per_seed_costs) statistics[t] = FreshSeedStatisticsJson(c);
      json run;
      run["terrains"] = group;
      run["optimum"] = OptimumJson(space, r.x);
      run["predicted_cost"] = r.predicted_cost;
      run["model_noise"] = r.model_noise;
      run["cost"] = costs;
      run["metrics"] = metrics;
      run["fresh_seeds"] = fresh;
      run["fresh_seed_statistics"] = statistics;
      // Falls of the tuned set on the fresh seeds (summed over the group's
      // terrains): a set that makes the walker fall is not exported.
      run["tuned_falls_on_fresh_seeds"] = tuned_falls;
      run["tuning_seeds"] = seeds;
      AddSearchOutcome(r, space, &run);
      return run;
    });
  };
  std::vector<std::function<json()>> finish(groups.size());
  std::vector<std::function<void(RolloutPool&)>> clients, background;
  for (size_t g = 0; g < groups.size(); ++g) {
    clients.push_back([&, g](RolloutPool& pool) { finish[g] = run_group(groups[g], pool); });
  }
  background.push_back([&](RolloutPool& pool) {
    std::vector<MeasureRequest> requests;
    for (const auto& group : groups) {
      for (const auto& setting : References(job, space)) {
        for (const auto& t : group) requests.push_back({setting.second, t});
      }
    }
    const std::vector<std::vector<GaitMetrics>> all = MeasurePerSeed(pool, requests, fresh);
    std::map<std::string, std::vector<std::vector<GaitMetrics>>> by_tag;
    size_t k = 0;
    for (const auto& group : groups) {
      std::vector<std::vector<GaitMetrics>>& mine = by_tag[GroupTag(group)];
      for (size_t i = 0; i < kReferenceCount - 1; ++i) {
        for (size_t ti = 0; ti < group.size(); ++ti) mine.push_back(all[k++]);
      }
    }
    reference_runs = std::move(by_tag);
  });
  RunOnSharedPool(job_pool, clients, background);
  std::vector<json> group_runs;
  for (auto& f : finish) group_runs.push_back(f());
  json result;
  result["runs"] = group_runs;
  return result;
}

json RunSyntheticJob(const TuneJob& job, const TuneRunOptions& opt, RolloutPool& job_pool,
                     std::chrono::steady_clock::time_point t0) {
  const ParameterSpace space = SpaceOf(job);
  const std::vector<std::string> terrains = SyntheticTerrains(job);
  const std::vector<uint64_t> seeds = DrawTuningSeeds(TuningSeedKey(job), job.seeds_per_evaluation);
  const std::vector<uint64_t> fresh = FreshSeedsOf(job);
  EvaluationStore store(opt.out_dir, opt.resume);
  ProgressBoard board(opt);
  auto run_terrain = [&](const std::string& terrain, RolloutPool& pool) {
    // One task per seed; the evaluation is the mean of the per-seed costs.
    RolloutPlan plan;
    plan.seeds = seeds;
    plan.tasks = [&job, terrain](const std::vector<double>& x, const std::vector<uint64_t>& s) {
      std::vector<RolloutTask> tasks;
      for (uint64_t seed : s) tasks.push_back({SettingFromVector(job, x), terrain, seed});
      return tasks;
    };
    plan.combine = [](const std::vector<double>&, const std::vector<uint64_t>&,
                      const std::vector<RolloutOutcome>& outcomes) {
      Evaluation e;
      std::vector<GaitMetrics> per_seed;
      std::vector<double> per_seed_cost;
      for (const auto& o : outcomes) {
        per_seed.push_back(o.metrics);
        per_seed_cost.push_back(o.metrics.at("synthetic_cost"));
      }
      e.metrics = AverageMetrics(per_seed);
      e.cost = e.metrics.at("synthetic_cost");
      RecordSeedNoise(per_seed_cost, &e);
      return e;
    };
    plan.adaptive = AdaptiveOf(job);
    std::vector<uint64_t> key_seeds = seeds;
    if (job.terrains_given) key_seeds.push_back(RunSalt(terrain));
    ProgressReporter progress(board, job.terrains_given ? terrain : "synthetic", job.evaluations,
                              pool.width(), t0);
    TrustRegionOptions tro = SearchOptions(job, opt);
    tro.batch = PoolBatches(plan, pool, progress);
    const TrustRegionResult r = MinimizeNoisyCost(space, kPoolOnly, key_seeds, {}, tro, &store);
    const std::vector<std::vector<GaitMetrics>> measured = MeasurePerSeed(
        pool, {{SettingFromVector(job, r.x), terrain}, {SettingFromVector(job, space.start), terrain}},
        fresh);
    std::vector<std::pair<std::string, std::vector<double>>> per_seed = {{"tuned", {}}, {"start", {}}};
    for (size_t k = 0; k < 2; ++k) {
      for (const auto& m : measured[k]) per_seed[k].second.push_back(m.at("synthetic_cost"));
    }
    json run;
    run["terrains"] = json::array({terrain});
    run["optimum"] = OptimumJson(space, r.x);
    run["known_optimum"] = OptimumJson(space, job.synthetic_optimum);
    run["predicted_cost"] = r.predicted_cost;
    run["cost"]["tuned"] = AverageMetrics(measured[0]).at("synthetic_cost");
    run["cost"]["start"] = AverageMetrics(measured[1]).at("synthetic_cost");
    run["fresh_seeds"] = fresh;
    run["tuning_seeds"] = seeds;
    run["fresh_seed_statistics"][terrain] = FreshSeedStatisticsJson(per_seed);
    AddSearchOutcome(r, space, &run);
    return run;
  };
  std::vector<json> runs(terrains.size());
  std::vector<std::function<void(RolloutPool&)>> clients;
  for (size_t t = 0; t < terrains.size(); ++t) {
    clients.push_back([&, t](RolloutPool& pool) { runs[t] = run_terrain(terrains[t], pool); });
  }
  RunOnSharedPool(job_pool, clients);
  json result;
  result["runs"] = runs;
  return result;
}

}  // namespace

RolloutFunction JobRollout(const TuneJob& job, const RolloutFunction& simulated) {
  if (job.source != GaitSourceKind::kSynthetic) return simulated;
  SyntheticCostOptions so;
  so.optimum = job.synthetic_optimum;
  for (const auto& v : job.variables) {
    so.range.push_back(v.upper - v.lower);
    so.curvature.push_back(3.0);
  }
  so.noise_sd = job.synthetic_noise_sd;
  so.noise_correlation = job.synthetic_noise_correlation;
  const CostFunction bowl = MakeSyntheticCost(so);
  return [bowl, job](const ControllerSetting& s, const std::string& terrain, uint64_t seed) {
    if (job.synthetic_delay_s > 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(job.synthetic_delay_s));
    }
    // Each listed terrain has noise of its own.
    const uint64_t noise_seed = terrain == "synthetic" ? seed : seed ^ (RunSalt(terrain) << 20);
    const Evaluation e = bowl(VectorOf(job, s), {noise_seed});
    GaitMetrics m = e.metrics;
    m["synthetic_cost"] = e.cost;
    return m;
  };
}
void ThrowIfTunedSetFell(const json& result) {
  std::string refused;
  for (const auto& run : result.at("runs")) {
    const int falls = run.value("tuned_falls_on_fresh_seeds", 0);
    if (falls > 0) {
      refused += (refused.empty() ? "" : "; ") + std::string("terrain ") +
                 run.at("terrains").dump() + ": the tuned set fell in " + std::to_string(falls) +
                 " of its fresh-seed trials";
    }
  }
  if (!refused.empty()) {
    throw std::runtime_error("no parameter file written (" + refused +
                             "; result.json has the history): narrow the bounds or raise "
                             "seeds_per_evaluation");
  }
}

void ThrowIfEveryEvaluationFailed(const json& result) {
  for (const auto& run : result.at("runs")) {
    if (!run.contains("history") || run["history"].empty()) continue;
    std::string first_error;
    bool any_ok = false;
    for (const auto& e : run["history"]) {
      any_ok = any_ok || e.value("ok", false);
      if (first_error.empty()) first_error = e.value("error", std::string());
    }
    if (!any_ok) {
      throw std::runtime_error("no parameter file written: terrain " + run.at("terrains").dump() +
                               ": all " + std::to_string(run["history"].size()) +
                               " evaluations failed (first: " + first_error +
                               "; result.json has the history)");
    }
  }
}

void AddResultHeader(const TuneJob& job, json* out) {
  json& result = *out;
  result["tool_version"] = ANKLETUNE_VERSION;
  result["job_file"] = job.job_file.string();
  result["job_sha"] = job.job_hash;
  result["job_hash_algorithm"] = "fnv1a64";
  result["source"] = job.source == GaitSourceKind::kSimulated ? "simulated"
                     : job.source == GaitSourceKind::kLogged  ? "logged"
                                                              : "synthetic";
  // Simulated and logged sessions are analysed with AnalysisOptions'
  // default strides: the shared rule (gait/stride_rule.h).
  result["stride_rule"] = gait::StrideRuleJson(gait::AnalysisOptions{}.strides);
  result["lyapunov_normalisation"] = gait::TimeNormalisationName(job.lyapunov_normalisation);
  result["search"] = {{"initial_radius", job.search_initial_radius},
                      {"min_radius", job.search_min_radius},
                      {"parallel_candidates", job.parallel_candidates}};
  if (job.adaptive_seeds_max > job.seeds_per_evaluation) {
    result["adaptive_seeds"] = {
        {"max", job.adaptive_seeds_max},
        {"step", job.seeds_per_evaluation},
        {"difference_se", job.adaptive_difference_se},
        {"criterion", "standard error of the paired cost difference to the incumbent (the best "
                      "evaluation of earlier batches) over their common seeds"}};
  }
  result["fresh_seed_key"] = FreshSeedKey(job);
  result["seed_key"] = TuningSeedKey(job);
  for (const char* k : {"optimum", "cost", "ipopt_status", "optima"}) result.erase(k);
  const json& runs = result["runs"];
  if (runs.is_array() && runs.size() == 1) {
    const json& first = runs[0];
    result["optimum"] = first["optimum"];
    if (first.contains("cost")) result["cost"] = first["cost"];
    if (first.contains("ipopt_status")) result["ipopt_status"] = first["ipopt_status"];
  } else if (runs.is_array()) {
    result["optima"] = json::array();
    for (const json& r : runs) {
      result["optima"].push_back({{"terrains", r.value("terrains", json::array())}, {"optimum", r.value("optimum", json())}});
    }
  }
}

std::string FreshSeedDefaultRule() {
  return "3 on up to 2 workers, max(16, ceil(workers / rollouts per fresh seed)) on more";
}

FreshSeedCount FreshSeedCountFor(const TuneJob& job, int workers, int tasks_per_seed) {
  if (job.fresh_seeds_given) return {job.fresh_seeds, "job key fresh_seeds"};
  if (workers <= 2) return {3, "default on up to 2 workers"};
  const int per = std::max(1, tasks_per_seed);
  const int count = std::max(16, (workers + per - 1) / per);
  return {count, "default on " + std::to_string(workers) + " workers (" + FreshSeedDefaultRule() +
                     "; " + std::to_string(per) + " rollouts per fresh seed)"};
}

json RunTuneJob(const TuneJob& job_in, const TuneRunOptions& opt) {
  if (opt.out_dir.empty()) throw InputError("tune: --out directory is required");
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) throw InputError(opt.out_dir.string() + ": cannot create: " + ec.message());

  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<RolloutPool> own_pool;
  RolloutPool* pool = opt.pool;
  if (job_in.source != GaitSourceKind::kLogged && pool == nullptr) {
    if (job_in.source == GaitSourceKind::kSimulated && !opt.rollout) {
      throw InputError("source = simulated needs the gait simulator (sim/), which is not available");
    }
    own_pool = MakeThreadPool(JobRollout(job_in, opt.rollout), opt.threads);
    pool = own_pool.get();
  }
  // The fresh seeds scale with the pool: the re-measures tuned, TC, AC10/15/20
  // (synthetic: tuned, start) on every terrain of the job.
  TuneJob job = job_in;
  FreshSeedCount fresh_count{job.fresh_seeds, "job key fresh_seeds"};
  if (pool != nullptr) {
    const int per_seed = job.source == GaitSourceKind::kSynthetic
                             ? 2 * static_cast<int>(SyntheticTerrains(job).size())
                             : kReferenceCount * static_cast<int>(job.terrains.size());
    fresh_count = FreshSeedCountFor(job, pool->width(), per_seed);
    job.fresh_seeds = fresh_count.count;
  }
  json result;
  switch (job.source) {
    case GaitSourceKind::kSynthetic: result = RunSyntheticJob(job, opt, *pool, t0); break;
    case GaitSourceKind::kSimulated: result = RunRolloutJob(job, opt, *pool, t0); break;
    case GaitSourceKind::kLogged: result = RunLoggedJob(job, opt.out_dir); break;
  }
  AddResultHeader(job, &result);
  if (pool != nullptr) {
    result["fresh_seed_count"] = {{"count", fresh_count.count}, {"rule", fresh_count.rule}};
  }
  // result.json is a function of the job alone, so a job killed and resumed
  // writes it byte for byte as an uninterrupted one; how much the checkpoints
  // saved goes beside it.
  json resume;
  resume["runs"] = json::array();
  for (json& run : result["runs"]) {
    resume["runs"].push_back({{"terrains", run.value("terrains", json::array())},
                              {"evaluations", run.value("evaluations", 0)},
                              {"reused_evaluations", run.value("reused_evaluations", 0)}});
    run.erase("reused_evaluations");
  }
  datasets::WriteFileAtomic(opt.out_dir / "resume.json", resume.dump(2));
  datasets::WriteFileAtomic(opt.out_dir / "result.json", result.dump(2));
  return result;
}

}  // namespace ankletune::tuning
