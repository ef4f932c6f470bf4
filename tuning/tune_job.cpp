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

// One line per finished evaluation: the caller's callback and
// DIR/progress.json.
class ProgressReporter {
 public:
  using Clock = std::chrono::steady_clock;
  ProgressReporter(const TuneRunOptions& opt, std::string tag, int budget, int workers,
                   Clock::time_point t0)
      : opt_(opt), tag_(std::move(tag)), budget_(budget), workers_(workers), t0_(t0) {}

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
    if (opt_.progress) opt_.progress(p);
    json j;
    j["run"] = tag_;
    j["evaluations_done"] = done_;
    j["evaluations_budget"] = budget_;
    j["best_cost"] = std::isfinite(best_) ? json(best_) : json(nullptr);
    j["elapsed_s"] = p.search.elapsed_s;
    j["eta_s"] = p.eta_s;
    j["workers"] = workers_;
    datasets::WriteFileAtomic(opt_.out_dir / "progress.json", j.dump(1));
  }

  const TuneRunOptions& opt_;
  std::string tag_;
  int budget_, workers_;
  Clock::time_point t0_;
  int done_ = 0, computed_ = 0;
  double best_ = std::numeric_limits<double>::infinity();
  std::vector<double> best_x_;
};

// The trust region's batches, rollout by rollout over the pool.
BatchEvaluator PoolBatches(const RolloutPlan& plan, RolloutPool& pool, ProgressReporter& progress) {
  return [&plan, &pool, &progress](const std::vector<std::vector<double>>& xs,
                                   const std::vector<uint64_t>& seeds, EvaluationStore* store,
                                   int* reused) {
    std::vector<Evaluation> out = EvaluateRolloutBatch(
        xs, seeds, plan, pool, store, reused, [&](const Evaluation& e) { progress.Computed(e); });
    progress.Reused(out, *reused);
    return out;
  };
}

// The evaluation's noise: the standard error of its per-seed costs, and how
// many seeds it took (noise-adaptive seeds).
void RecordSeedNoise(const std::vector<double>& per_seed_cost, Evaluation* e) {
  e->metrics["seeds_used"] = static_cast<double>(per_seed_cost.size());
  const double se = MeanAndStandardError(per_seed_cost).se;
  if (std::isfinite(se)) e->metrics["cost_se"] = se;
}

// Noise-adaptive seeds: seeds_per_evaluation more, continuing the tuning
// seeds, while the cost's standard error is above the job's target.
std::function<std::vector<uint64_t>(const Evaluation&, const std::vector<uint64_t>&)> MoreSeeds(
    const TuneJob& job) {
  if (job.adaptive_seeds_max <= job.seeds_per_evaluation) return {};
  const int step = job.seeds_per_evaluation, most = job.adaptive_seeds_max;
  const double target = job.adaptive_cost_se;
  const uint64_t key = TuningSeedKey(job);
  return [step, most, target, key](const Evaluation& e, const std::vector<uint64_t>& s) {
    const auto se = e.metrics.find("cost_se");
    const int have = static_cast<int>(s.size());
    if (e.infeasible || have >= most || se == e.metrics.end() || se->second <= target) {
      return std::vector<uint64_t>{};
    }
    return DrawTuningSeeds(key, std::min(step, most - have), have);
  };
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

json OptimumJson(const ParameterSpace& space, const std::vector<double>& x) {
  json j;
  for (size_t i = 0; i < space.names.size(); ++i) j[space.names[i]] = x[i];
  return j;
}

// Simulated (or injected) rollouts: one optimisation per terrain, or one
// shared across terrains, then re-measurement on fresh seeds.
json RunRolloutJob(const TuneJob& job, const TuneRunOptions& opt, RolloutPool& pool,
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
  json runs = json::array();
  for (const auto& group : groups) {
    std::string tag;
    for (const auto& t : group) tag += (tag.empty() ? "" : "+") + t;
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
    plan.more_seeds = MoreSeeds(job);
    std::vector<uint64_t> group_seeds = seeds;
    uint64_t salt = 0;
    for (char ch : tag) salt = salt * 131 + static_cast<unsigned char>(ch);
    group_seeds.push_back(salt);
    ProgressReporter progress(opt, tag, job.evaluations, pool.width(), t0);
    TrustRegionOptions tro = SearchOptions(job, opt);
    tro.batch = PoolBatches(plan, pool, progress);
    const TrustRegionResult r =
        MinimizeNoisyCost(space, kPoolOnly, group_seeds, constraints, tro, &store);

    // Re-measure on fresh seeds: tuned, TC and the paper's AC settings, all
    // at once on the pool.
    std::vector<std::pair<std::string, ControllerSetting>> settings;
    settings.push_back({"tuned", SettingFromVector(job, r.x)});
    ControllerSetting tcs;
    tcs.admittance = false;
    settings.push_back({"tc", tcs});
    for (double kd : {10.0, 15.0, 20.0}) {
      ControllerSetting ac = SettingFromVector(job, space.start);
      ac.k_d_nm_per_deg = kd;
      ac.feedback_gain_k = 0.45;
      ac.b_d_nms_per_deg = 0.0;
      ac.equilibrium_offset_deg = 0.0;
      settings.push_back({"ac" + std::to_string(static_cast<int>(kd)), ac});
    }
    std::vector<MeasureRequest> requests;
    for (const auto& setting : settings) {
      for (const auto& t : group) requests.push_back({setting.second, t});
    }
    const std::vector<std::vector<GaitMetrics>> measured = MeasurePerSeed(pool, requests, fresh);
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
    run["ipopt_status"] = r.ipopt_status;
    run["ipopt_converged"] = r.ipopt_converged;
    run["converged"] = r.converged;
    run["stop_reason"] = r.stop_reason;
    run["evaluations"] = r.evaluations.size();
    run["reused_evaluations"] = r.reused_evaluations;
    run["history"] = HistoryJson(r, space);
    runs.push_back(run);
  }
  json result;
  result["runs"] = runs;
  return result;
}

json RunSyntheticJob(const TuneJob& job, const TuneRunOptions& opt, RolloutPool& pool,
                     std::chrono::steady_clock::time_point t0) {
  const ParameterSpace space = SpaceOf(job);
  // One task per seed; the evaluation is the mean of the per-seed costs.
  RolloutPlan plan;
  const std::vector<uint64_t> seeds = DrawTuningSeeds(TuningSeedKey(job), job.seeds_per_evaluation);
  plan.seeds = seeds;
  plan.tasks = [&job](const std::vector<double>& x, const std::vector<uint64_t>& s) {
    std::vector<RolloutTask> tasks;
    for (uint64_t seed : s) tasks.push_back({SettingFromVector(job, x), "synthetic", seed});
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
  plan.more_seeds = MoreSeeds(job);
  EvaluationStore store(opt.out_dir, opt.resume);
  ProgressReporter progress(opt, "synthetic", job.evaluations, pool.width(), t0);
  TrustRegionOptions tro = SearchOptions(job, opt);
  tro.batch = PoolBatches(plan, pool, progress);
  const TrustRegionResult r = MinimizeNoisyCost(space, kPoolOnly, seeds, {}, tro, &store);
  const std::vector<uint64_t> fresh = FreshSeedsOf(job);
  const std::vector<std::vector<GaitMetrics>> measured = MeasurePerSeed(
      pool, {{SettingFromVector(job, r.x), "synthetic"}, {SettingFromVector(job, space.start), "synthetic"}},
      fresh);
  std::vector<std::pair<std::string, std::vector<double>>> per_seed = {{"tuned", {}}, {"start", {}}};
  for (size_t k = 0; k < 2; ++k) {
    for (const auto& m : measured[k]) per_seed[k].second.push_back(m.at("synthetic_cost"));
  }
  json run;
  run["terrains"] = json::array({"synthetic"});
  run["optimum"] = OptimumJson(space, r.x);
  run["known_optimum"] = OptimumJson(space, job.synthetic_optimum);
  run["predicted_cost"] = r.predicted_cost;
  run["cost"]["tuned"] = AverageMetrics(measured[0]).at("synthetic_cost");
  run["cost"]["start"] = AverageMetrics(measured[1]).at("synthetic_cost");
  run["fresh_seeds"] = fresh;
  run["tuning_seeds"] = seeds;
  run["fresh_seed_statistics"]["synthetic"] = FreshSeedStatisticsJson(per_seed);
  run["ipopt_status"] = r.ipopt_status;
  run["ipopt_converged"] = r.ipopt_converged;
  run["converged"] = r.converged;
  run["stop_reason"] = r.stop_reason;
  run["evaluations"] = r.evaluations.size();
  run["reused_evaluations"] = r.reused_evaluations;
  run["history"] = HistoryJson(r, space);
  json result;
  result["runs"] = json::array({run});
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
  return [bowl, job](const ControllerSetting& s, const std::string&, uint64_t seed) {
    if (job.synthetic_delay_s > 0) {
      std::this_thread::sleep_for(std::chrono::duration<double>(job.synthetic_delay_s));
    }
    const Evaluation e = bowl(VectorOf(job, s), {seed});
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
    result["adaptive_seeds"] = {{"max", job.adaptive_seeds_max}, {"cost_se", job.adaptive_cost_se}};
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

json RunTuneJob(const TuneJob& job, const TuneRunOptions& opt) {
  if (opt.out_dir.empty()) throw InputError("tune: --out directory is required");
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  if (ec) throw InputError(opt.out_dir.string() + ": cannot create: " + ec.message());

  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<RolloutPool> own_pool;
  RolloutPool* pool = opt.pool;
  if (job.source != GaitSourceKind::kLogged && pool == nullptr) {
    if (job.source == GaitSourceKind::kSimulated && !opt.rollout) {
      throw InputError("source = simulated needs the gait simulator (sim/), which is not available");
    }
    own_pool = MakeThreadPool(JobRollout(job, opt.rollout), opt.threads);
    pool = own_pool.get();
  }
  json result;
  switch (job.source) {
    case GaitSourceKind::kSynthetic: result = RunSyntheticJob(job, opt, *pool, t0); break;
    case GaitSourceKind::kSimulated: result = RunRolloutJob(job, opt, *pool, t0); break;
    case GaitSourceKind::kLogged: result = RunLoggedJob(job, opt.out_dir); break;
  }
  AddResultHeader(job, &result);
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
