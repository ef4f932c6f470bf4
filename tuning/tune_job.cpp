#include "tuning/tune_job.h"

#include <toml++/toml.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <atomic>
#include <set>
#include <thread>
#include <sstream>

#include "ankletune_version.h"
#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"
#include "datasets/number_rule.h"
#include "gait/analysis.h"
#include "datasets/input_error.h"
#include "gait/cycles.h"
#include "gait/stride_rule.h"
#include "tuning/logged_surrogate.h"
#include "tuning/sim_rollout.h"
#include "tuning/stability_cost.h"
#include "tuning/synthetic_cost.h"

namespace ankletune::tuning {
namespace fs = std::filesystem;
using datasets::InputError;
using nlohmann::json;

namespace {

// The tuning variables, in the order a job's vector holds them.
const std::vector<std::string> kVariableNames = {"K_d_nm_per_deg", "K", "B_d_nms_per_deg",
                                                 "equilibrium_offset_deg"};

std::string VariableList() {
  std::string list;
  for (const auto& n : kVariableNames) list += (list.empty() ? "" : ", ") + n;
  return list;
}

// Device ranges (controllers/ safety limits speak N·m/rad; these are the
// same limits in the file units).
struct Range {
  double lower, upper;
};
const std::map<std::string, Range> kDeviceRange = {
    {"K_d_nm_per_deg", {2.0, 40.0}}, {"K", {0.0, 2.0}}, {"B_d_nms_per_deg", {0.0, 1.0}},
    {"equilibrium_offset_deg", {-10.0, 10.0}}};

std::string Where(const fs::path& origin, const std::string& key) {
  return origin.string() + ": " + key;
}

void CheckKeys(const toml::table& t, const std::set<std::string>& allowed, const fs::path& origin,
               const std::string& table) {
  for (const auto& [k, v] : t) {
    const std::string key(k.str());
    if (!allowed.count(key)) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(Where(origin, (table.empty() ? "" : table + ".") + key) +
                       ": unknown key (allowed: " + list + ")");
    }
  }
}

double Number(const toml::node& n, const fs::path& origin, const std::string& key) {
  if (auto v = n.value<double>()) {
    datasets::RequireNumber(*v, {},
                            origin.string() + ":" + std::to_string(n.source().begin.line) + ":" +
                                std::to_string(n.source().begin.column),
                            key, datasets::PlausibleRangeOf(key));
    return *v;
  }
  throw InputError(Where(origin, key) + ": expected a number");
}

template <typename T>
void Get(const toml::table& t, const std::string& key, T* out, const fs::path& origin,
         const std::string& prefix) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return;
  if constexpr (std::is_same_v<T, double>) {
    *out = Number(*n, origin, prefix + key);
  } else if constexpr (std::is_same_v<T, int>) {
    auto v = n->value<int64_t>();
    if (!v) throw InputError(Where(origin, prefix + key) + ": expected an integer");
    *out = static_cast<int>(*v);
  } else if constexpr (std::is_same_v<T, bool>) {
    auto v = n->value<bool>();
    if (!v) throw InputError(Where(origin, prefix + key) + ": expected true or false");
    *out = *v;
  } else {
    auto v = n->value<std::string>();
    if (!v) throw InputError(Where(origin, prefix + key) + ": expected a string");
    *out = *v;
  }
}

const toml::table* Table(const toml::table& t, const std::string& key, const fs::path& origin) {
  const toml::node* n = t.get(key);
  if (n == nullptr) return nullptr;
  if (!n->is_table()) throw InputError(Where(origin, key) + ": expected a table");
  return n->as_table();
}

std::vector<uint64_t> Seeds(uint64_t base, int count) {
  std::vector<uint64_t> s;
  for (int i = 0; i < count; ++i) s.push_back(base + static_cast<uint64_t>(i));
  return s;
}

// Seeds used while tuning start at 1000; re-measurement uses fresh ones.
constexpr uint64_t kTuningSeedBase = 1000;
constexpr uint64_t kFreshSeedBase = 900000;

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

TuneJob ParseTuneJob(const std::string& text, const fs::path& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin.string());
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << origin.string() << ":" << e.source().begin.line << ":" << e.source().begin.column
       << ": " << e.description();
    throw InputError(os.str());
  }
  TuneJob job;
  job.job_file = origin;
  job.job_hash = datasets::Fnv1a64Hex(text);
  CheckKeys(root,
            {"source", "evaluations", "wall_time_s", "seeds_per_evaluation", "fresh_seeds",
             "share_across_terrains", "terrains", "subject", "variables", "weights",
             "constraints", "simulation", "logged", "synthetic", "search", "analysis"},
            origin, "");
  std::string source = "simulated";
  Get(root, "source", &source, origin, "");
  if (source == "simulated") {
    job.source = GaitSourceKind::kSimulated;
  } else if (source == "logged") {
    job.source = GaitSourceKind::kLogged;
  } else if (source == "synthetic") {
    job.source = GaitSourceKind::kSynthetic;
  } else {
    throw InputError(Where(origin, "source") + ": '" + source +
                     "' is not one of simulated, logged, synthetic");
  }
  Get(root, "evaluations", &job.evaluations, origin, "");
  Get(root, "wall_time_s", &job.wall_time_s, origin, "");
  Get(root, "seeds_per_evaluation", &job.seeds_per_evaluation, origin, "");
  Get(root, "fresh_seeds", &job.fresh_seeds, origin, "");
  Get(root, "share_across_terrains", &job.share_across_terrains, origin, "");
  if (job.evaluations < 1 || job.evaluations > 100000) {
    throw InputError(Where(origin, "evaluations") + ": must be in [1, 100000], got " +
                     std::to_string(job.evaluations));
  }
  if (!(job.wall_time_s > 0)) throw InputError(Where(origin, "wall_time_s") + ": must be > 0");
  if (job.seeds_per_evaluation < 1 || job.fresh_seeds < 1) {
    throw InputError(Where(origin, "seeds_per_evaluation/fresh_seeds") + ": must be >= 1");
  }
  if (const toml::node* n = root.get("terrains")) {
    const toml::array* arr = n->as_array();
    if (arr == nullptr || arr->empty()) {
      throw InputError(Where(origin, "terrains") + ": expected a non-empty array of \"rigid\" or kN/m");
    }
    job.terrains.clear();
    for (const auto& e : *arr) {
      if (auto s = e.value<std::string>()) {
        job.terrains.push_back(*s);
      } else if (auto d = e.value<double>()) {
        datasets::RequireNumber(*d, {}, Where(origin, "terrains"), "terrain stiffness (kN/m)",
                                datasets::PlausibleRange{0.0, 1e6, "kN/m"});
        std::ostringstream os;
        os << *d;
        job.terrains.push_back(os.str());
      } else {
        throw InputError(Where(origin, "terrains") + ": entries must be \"rigid\" or numbers (kN/m)");
      }
      const std::string& t = job.terrains.back();
      if (t != "rigid") {
        char* end = nullptr;
        const double k = std::strtod(t.c_str(), &end);
        if (end == t.c_str() || *end != '\0' || !(k > 0)) {
          throw InputError(Where(origin, "terrains") + ": '" + t +
                           "' is not \"rigid\" or a positive stiffness in kN/m");
        }
      }
    }
  }
  if (const toml::table* s = Table(root, "subject", origin)) {
    CheckKeys(*s, {"id", "mass_kg", "leg_length_m"}, origin, "subject");
    Get(*s, "id", &job.subject_id, origin, "subject.");
    Get(*s, "mass_kg", &job.mass_kg, origin, "subject.");
    Get(*s, "leg_length_m", &job.leg_length_m, origin, "subject.");
    if (!(job.mass_kg > 20 && job.mass_kg < 200)) {
      throw InputError(Where(origin, "subject.mass_kg") + ": must be in (20, 200) kg");
    }
    if (!(job.leg_length_m > 0.5 && job.leg_length_m < 1.3)) {
      throw InputError(Where(origin, "subject.leg_length_m") + ": must be in (0.5, 1.3) m");
    }
  }
  const toml::table* vars = Table(root, "variables", origin);
  if (vars == nullptr || vars->empty()) {
    throw InputError(Where(origin, "variables") +
                     ": at least one of " + VariableList() + " is required");
  }
  for (const std::string& name : kVariableNames) {
    const toml::table* v = Table(*vars, name, origin);
    if (v == nullptr) continue;
    const std::string prefix = "variables." + name + ".";
    CheckKeys(*v, {"lower", "upper", "start"}, origin, "variables." + name);
    TuningVariable tv;
    tv.name = name;
    if (!v->get("lower") || !v->get("upper")) {
      throw InputError(Where(origin, prefix + "lower/upper") + ": both bounds are required");
    }
    Get(*v, "lower", &tv.lower, origin, prefix);
    Get(*v, "upper", &tv.upper, origin, prefix);
    tv.start = 0.5 * (tv.lower + tv.upper);
    Get(*v, "start", &tv.start, origin, prefix);
    const Range dev = kDeviceRange.at(name);
    if (!(tv.lower < tv.upper)) {
      throw InputError(Where(origin, prefix + "lower/upper") + ": empty bounds [" +
                       std::to_string(tv.lower) + ", " + std::to_string(tv.upper) + "]");
    }
    if (tv.lower < dev.lower || tv.upper > dev.upper) {
      throw InputError(Where(origin, prefix + "lower/upper") + ": [" + std::to_string(tv.lower) +
                       ", " + std::to_string(tv.upper) + "] leaves the device range [" +
                       std::to_string(dev.lower) + ", " + std::to_string(dev.upper) + "]");
    }
    if (!(tv.start >= tv.lower && tv.start <= tv.upper)) {
      throw InputError(Where(origin, prefix + "start") + ": outside [lower, upper]");
    }
    job.variables.push_back(tv);
  }
  for (const auto& [k, v] : *vars) {
    if (std::find(kVariableNames.begin(), kVariableNames.end(), std::string(k.str())) ==
        kVariableNames.end()) {
      throw InputError(Where(origin, "variables." + std::string(k.str())) +
                       ": unknown variable (allowed: " + VariableList() + ")");
    }
  }
  if (const toml::table* w = Table(root, "weights", origin)) {
    CheckKeys(*w,
              {"lambda_s_ml", "lambda_s_ap", "lambda_s_vt", "lambda_l_ml", "lambda_l_ap",
               "lambda_l_vt", "mos_ml_deficit", "mos_ap_deficit", "quasi_stiffness_tracking",
               "regularisation", "fall_penalty"},
              origin, "weights");
    const char* dirs[3] = {"ml", "ap", "vt"};
    for (int d = 0; d < 3; ++d) {
      Get(*w, std::string("lambda_s_") + dirs[d], &job.weights.lambda_s[d], origin, "weights.");
      Get(*w, std::string("lambda_l_") + dirs[d], &job.weights.lambda_l[d], origin, "weights.");
    }
    Get(*w, "mos_ml_deficit", &job.weights.mos_ml_deficit, origin, "weights.");
    Get(*w, "mos_ap_deficit", &job.weights.mos_ap_deficit, origin, "weights.");
    Get(*w, "quasi_stiffness_tracking", &job.weights.quasi_stiffness_tracking, origin, "weights.");
    Get(*w, "regularisation", &job.weights.regularisation, origin, "weights.");
    Get(*w, "fall_penalty", &job.weights.fall_penalty, origin, "weights.");
    for (const auto& [k, v] : *w) {
      if (Number(v, origin, "weights." + std::string(k.str())) < 0) {
        throw InputError(Where(origin, "weights." + std::string(k.str())) + ": must be >= 0");
      }
    }
  }
  if (job.source != GaitSourceKind::kSynthetic && job.weights.AllZero()) {
    throw InputError(Where(origin, "weights") + ": all stability weights are zero; nothing to tune");
  }
  if (const toml::table* c = Table(root, "constraints", origin)) {
    CheckKeys(*c,
              {"mos_ml_at_least_tc", "peak_motor_power_w_max", "ankle_angle_min_deg",
               "ankle_angle_max_deg"},
              origin, "constraints");
    Get(*c, "mos_ml_at_least_tc", &job.mos_ml_at_least_tc, origin, "constraints.");
    Get(*c, "peak_motor_power_w_max", &job.peak_motor_power_w_max, origin, "constraints.");
    Get(*c, "ankle_angle_min_deg", &job.ankle_angle_min_deg, origin, "constraints.");
    Get(*c, "ankle_angle_max_deg", &job.ankle_angle_max_deg, origin, "constraints.");
  }
  if (const toml::table* a = Table(root, "analysis", origin)) {
    CheckKeys(*a, {"lyapunov_normalisation"}, origin, "analysis");
    std::string name = gait::TimeNormalisationName(job.lyapunov_normalisation);
    Get(*a, "lyapunov_normalisation", &name, origin, "analysis.");
    job.lyapunov_normalisation =
        gait::ParseTimeNormalisation(name, Where(origin, "analysis.lyapunov_normalisation"));
  }
  if (const toml::table* s = Table(root, "search", origin)) {
    CheckKeys(*s, {"initial_radius", "min_radius"}, origin, "search");
    Get(*s, "initial_radius", &job.search_initial_radius, origin, "search.");
    Get(*s, "min_radius", &job.search_min_radius, origin, "search.");
    TrustRegionOptions tro;
    tro.initial_radius = job.search_initial_radius;
    tro.min_radius = job.search_min_radius;
    std::string why;
    if (!tro.IsValid(&why)) throw InputError(Where(origin, "search") + ": " + why);
  }
  if (const toml::table* s = Table(root, "simulation", origin)) {
    CheckKeys(*s, {"strides", "speed_m_per_s"}, origin, "simulation");
    Get(*s, "strides", &job.strides, origin, "simulation.");
    Get(*s, "speed_m_per_s", &job.speed_m_per_s, origin, "simulation.");
    if (job.strides < 10) throw InputError(Where(origin, "simulation.strides") + ": must be >= 10");
  }
  if (const toml::table* l = Table(root, "logged", origin)) {
    CheckKeys(*l, {"sessions"}, origin, "logged");
    if (const toml::node* n = l->get("sessions")) {
      const toml::array* arr = n->as_array();
      if (arr == nullptr) throw InputError(Where(origin, "logged.sessions") + ": expected an array");
      for (const auto& e : *arr) {
        auto s = e.value<std::string>();
        if (!s) throw InputError(Where(origin, "logged.sessions") + ": entries must be paths");
        fs::path p(*s);
        if (p.is_relative()) p = origin.parent_path() / p;
        job.logged_sessions.push_back(p);
      }
    }
  }
  if (job.source == GaitSourceKind::kSimulated) {
    const int needed = MinRolloutStrides(job.weights);
    if (job.strides < needed && !WeightedMetricNames(job.weights).empty()) {
      throw InputError(Where(origin, "simulation.strides") + ": " + std::to_string(job.strides) +
                       " strides cannot give every weighted metric (" +
                       WeightedMetricNames(job.weights).front() + ", ...) under the stride rule (" +
                       gait::StrideRuleText(gait::AnalysisOptions{}.strides) + "); at least " +
                       std::to_string(needed) +
                       " needed, or give the metrics weight 0 in [weights]");
    }
  }
  if (job.source == GaitSourceKind::kLogged) {
    for (const auto& v : job.variables) {
      if (v.name == "equilibrium_offset_deg") {
        throw InputError(Where(origin, "variables.equilibrium_offset_deg") +
                         ": source = logged cannot tune it (the logged trials record K_d, K "
                         "and B_d only); use source = simulated");
      }
    }
    if (job.logged_sessions.empty()) {
      throw InputError(Where(origin, "logged.sessions") + ": source = logged needs sessions");
    }
    for (const auto& p : job.logged_sessions) {
      if (!fs::is_directory(p)) {
        throw InputError(Where(origin, "logged.sessions") + ": '" + p.string() +
                         "' is not a session directory");
      }
    }
  }
  if (const toml::table* s = Table(root, "synthetic", origin)) {
    CheckKeys(*s, {"optimum", "noise_sd", "evaluation_delay_s"}, origin, "synthetic");
    Get(*s, "noise_sd", &job.synthetic_noise_sd, origin, "synthetic.");
    Get(*s, "evaluation_delay_s", &job.synthetic_delay_s, origin, "synthetic.");
    if (!(job.synthetic_delay_s >= 0 && job.synthetic_delay_s <= 60)) {
      throw InputError(Where(origin, "synthetic.evaluation_delay_s") + ": must be in [0, 60] s");
    }
    if (const toml::node* n = s->get("optimum")) {
      const toml::array* arr = n->as_array();
      if (arr == nullptr) throw InputError(Where(origin, "synthetic.optimum") + ": expected an array");
      for (const auto& e : *arr) job.synthetic_optimum.push_back(Number(e, origin, "synthetic.optimum"));
    }
  }
  if (job.source == GaitSourceKind::kSynthetic &&
      job.synthetic_optimum.size() != job.variables.size()) {
    throw InputError(Where(origin, "synthetic.optimum") + ": needs one value per variable (" +
                     std::to_string(job.variables.size()) + ")");
  }
  return job;
}

TuneJob ReadTuneJob(const fs::path& path) {
  return ParseTuneJob(datasets::ReadFile(path), path);
}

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

// Mean metrics of a setting over seeds, in parallel.
GaitMetrics Measure(const TuneRunOptions& opt, const ControllerSetting& s,
                    const std::string& terrain, const std::vector<uint64_t>& seeds) {
  std::vector<GaitMetrics> runs(seeds.size());
  std::vector<std::thread> pool;
  std::atomic<size_t> next{0};
  auto worker = [&] {
    for (size_t i = next++; i < seeds.size(); i = next++) runs[i] = opt.rollout(s, terrain, seeds[i]);
  };
  for (int t = 1; t < std::min<int>(opt.threads, static_cast<int>(seeds.size())); ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  return AverageMetrics(runs);
}

// Baseline metrics (TC) per terrain, a baseline record of the job's store.
GaitMetrics Baseline(const TuneRunOptions& opt, const std::string& terrain,
                     const std::vector<uint64_t>& seeds, const std::string& tag,
                     const StabilityWeights& job_weights, EvaluationStore* store) {
  const std::string name = tag + "_" + terrain;
  if (auto found = store->FindBaseline(name, seeds)) return *found;
  ControllerSetting tc;
  tc.admittance = false;
  const GaitMetrics m = Measure(opt, tc, terrain, seeds);
  const std::string missing = MissingWeightedMetrics(m, job_weights);
  if (!missing.empty()) {
    throw InputError("TC baseline on terrain " + terrain + ": weighted metrics not computed (" +
                     missing + "); the cost would read them as 0: give them weight 0 in "
                     "[weights] or simulate more strides");
  }
  store->RecordBaseline(name, seeds, m);
  return m;
}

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
json RunRolloutJob(const TuneJob& job, const TuneRunOptions& opt) {
  if (!opt.rollout) {
    throw InputError("source = simulated needs the gait simulator (sim/), which is not available");
  }
  const ParameterSpace space = SpaceOf(job);
  const std::vector<uint64_t> seeds = Seeds(kTuningSeedBase, job.seeds_per_evaluation);
  const std::vector<uint64_t> fresh = Seeds(kFreshSeedBase, job.fresh_seeds);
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
    for (const auto& t : group) tc[t] = Baseline(opt, t, seeds, "tuning", job.weights, &store);
    std::vector<MetricConstraint> constraints = ConstraintsOf(job, tc[group.front()]);

    // Cost: the sum over the group's terrains, metrics of the first terrain
    // for the constraints (per-terrain runs have a single terrain).
    CostFunction cost = [&, group](const std::vector<double>& x, const std::vector<uint64_t>& s) {
      Evaluation e;
      const ControllerSetting setting = SettingFromVector(job, x);
      double total = 0.0;
      for (size_t ti = 0; ti < group.size(); ++ti) {
        std::vector<GaitMetrics> per_seed;
        for (uint64_t seed : s) per_seed.push_back(opt.rollout(setting, group[ti], seed));
        for (size_t k = 0; k < per_seed.size(); ++k) {
          const GaitMetrics& one = per_seed[k];
          const auto fell = one.find("fell");
          if (fell != one.end() && fell->second > 0.0) {
            e.infeasible = true;
            continue;  // the fall penalty carries the cost
          }
          const std::string missing = MissingWeightedMetrics(one, job.weights);
          if (!missing.empty()) {
            throw std::runtime_error("terrain " + group[ti] + ", seed " + std::to_string(s[k]) +
                                     ": weighted metrics not computed: " + missing);
          }
        }
        const GaitMetrics m = AverageMetrics(per_seed);
        total += StabilityCost(m, tc.at(group[ti]), job.weights, setting.k_d_nm_per_deg,
                               space.ToUnit(x), u_start);
        if (ti == 0) e.metrics = m;
      }
      e.cost = total;
      return e;
    };
    TrustRegionOptions tro = SearchOptions(job, opt);
    // Per-group evaluations share one store; keys include the terrain via
    // a seed offset so groups never collide.
    std::vector<uint64_t> group_seeds = seeds;
    uint64_t salt = 0;
    for (char ch : tag) salt = salt * 131 + static_cast<unsigned char>(ch);
    group_seeds.push_back(salt);
    CostFunction salted = [&cost, n = seeds.size()](const std::vector<double>& x,
                                                   const std::vector<uint64_t>& s) {
      return cost(x, std::vector<uint64_t>(s.begin(), s.begin() + static_cast<long>(n)));
    };
    auto progress = [&](const TrustRegionProgress& p) {
      if (opt.progress) opt.progress({tag, p});
    };
    const TrustRegionResult r =
        MinimizeNoisyCost(space, salted, group_seeds, constraints, tro, &store, progress);

    // Re-measure on fresh seeds: tuned, TC and the paper's AC settings.
    json costs, metrics;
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
    std::map<std::string, GaitMetrics> tc_fresh;
    for (const auto& t : group) tc_fresh[t] = Measure(opt, tcs, t, fresh);
    int tuned_falls = 0;
    for (const auto& [name, setting] : settings) {
      double total = 0.0;
      json per_terrain;
      for (const auto& t : group) {
        const GaitMetrics m = (name == "tc") ? tc_fresh[t] : Measure(opt, setting, t, fresh);
        const auto fell = m.find("fell");
        if (name == "tuned" && fell != m.end()) {
          tuned_falls += static_cast<int>(std::lround(fell->second * static_cast<double>(fresh.size())));
        }
        const std::vector<double> xs = setting.admittance ? VectorOf(job, setting) : space.start;
        total += StabilityCost(m, tc_fresh[t], job.weights, setting.k_d_nm_per_deg,
                               space.ToUnit(xs), u_start);
        per_terrain[t] = MetricsJson(m);
      }
      costs[name] = total;
      metrics[name] = per_terrain;
      metrics[name]["setting"] = SettingJson(setting);
    }
    json run;
    run["terrains"] = group;
    run["optimum"] = OptimumJson(space, r.x);
    run["predicted_cost"] = r.predicted_cost;
    run["model_noise"] = r.model_noise;
    run["cost"] = costs;
    run["metrics"] = metrics;
    run["fresh_seeds"] = fresh;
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

json RunSyntheticJob(const TuneJob& job, const TuneRunOptions& opt) {
  const ParameterSpace space = SpaceOf(job);
  SyntheticCostOptions so;
  so.optimum = job.synthetic_optimum;
  for (const auto& v : job.variables) {
    so.range.push_back(v.upper - v.lower);
    so.curvature.push_back(3.0);
  }
  so.noise_sd = job.synthetic_noise_sd;
  const CostFunction bowl = MakeSyntheticCost(so);
  const double delay_s = job.synthetic_delay_s;
  const CostFunction cost = [bowl, delay_s](const std::vector<double>& x,
                                            const std::vector<uint64_t>& s) {
    if (delay_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(delay_s));
    return bowl(x, s);
  };
  EvaluationStore store(opt.out_dir, opt.resume);
  const TrustRegionOptions tro = SearchOptions(job, opt);
  const std::vector<uint64_t> seeds = Seeds(kTuningSeedBase, job.seeds_per_evaluation);
  auto progress = [&](const TrustRegionProgress& p) {
    if (opt.progress) opt.progress({"synthetic", p});
  };
  const TrustRegionResult r = MinimizeNoisyCost(space, cost, seeds, {}, tro, &store, progress);
  const std::vector<uint64_t> fresh = Seeds(kFreshSeedBase, job.fresh_seeds);
  json run;
  run["terrains"] = json::array({"synthetic"});
  run["optimum"] = OptimumJson(space, r.x);
  run["known_optimum"] = OptimumJson(space, job.synthetic_optimum);
  run["predicted_cost"] = r.predicted_cost;
  run["cost"]["tuned"] = cost(r.x, fresh).cost;
  run["cost"]["start"] = cost(space.start, fresh).cost;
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
                      {"min_radius", job.search_min_radius}};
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

  json result;
  switch (job.source) {
    case GaitSourceKind::kSynthetic: result = RunSyntheticJob(job, opt); break;
    case GaitSourceKind::kSimulated: result = RunRolloutJob(job, opt); break;
    case GaitSourceKind::kLogged: result = RunLoggedJob(job, opt.out_dir); break;
  }
  AddResultHeader(job, &result);
  // result.json is a function of the job alone, so a job killed and resumed
  // writes it byte for byte as an uninterrupted one; how much the checkpoints
  // saved goes beside it.
  json resume;
  resume["runs"] = json::array();
  for (json& run : result["runs"]) {
    resume["runs"].push_back({{"terrains", run["terrains"]},
                              {"evaluations", run.value("evaluations", 0)},
                              {"reused_evaluations", run.value("reused_evaluations", 0)}});
    run.erase("reused_evaluations");
  }
  datasets::WriteFileAtomic(opt.out_dir / "result.json", result.dump(2));
  datasets::WriteFileAtomic(opt.out_dir / "resume.json", resume.dump(2));
  return result;
}

}  // namespace ankletune::tuning
