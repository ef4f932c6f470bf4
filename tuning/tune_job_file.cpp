// The job file: TOML text -> TuneJob, every key checked (tune_job.h).
#include "tuning/tune_job.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"
#include "datasets/input_error.h"
#include "datasets/number_rule.h"
#include "gait/analysis.h"
#include "gait/stride_rule.h"
#include "tuning/sim_rollout.h"
#include "tuning/stability_cost.h"

namespace ankletune::tuning {
namespace fs = std::filesystem;
using datasets::InputError;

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
             "fresh_seed_key",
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
  if (root.get("fresh_seeds")) {
    Get(root, "fresh_seeds", &job.fresh_seeds, origin, "");
    job.fresh_seeds_given = true;
    if (job.fresh_seeds < 1 || job.fresh_seeds > 10000) {
      throw InputError(Where(origin, "fresh_seeds") + ": must be in [1, 10000], got " +
                       std::to_string(job.fresh_seeds) + " (leave it out for the default: " +
                       FreshSeedDefaultRule() + ")");
    }
  }
  if (const toml::node* n = root.get("fresh_seed_key")) {
    const auto v = n->value<int64_t>();
    if (!v || *v < 0) throw InputError(Where(origin, "fresh_seed_key") + ": expected an integer >= 0");
    job.fresh_seed_key = static_cast<uint64_t>(*v);
    job.fresh_seed_key_given = true;
  }
  Get(root, "share_across_terrains", &job.share_across_terrains, origin, "");
  if (job.evaluations < 1 || job.evaluations > 100000) {
    throw InputError(Where(origin, "evaluations") + ": must be in [1, 100000], got " +
                     std::to_string(job.evaluations));
  }
  if (!(job.wall_time_s > 0)) throw InputError(Where(origin, "wall_time_s") + ": must be > 0");
  if (job.seeds_per_evaluation < 1 || job.seeds_per_evaluation > 10000) {
    throw InputError(Where(origin, "seeds_per_evaluation") + ": must be in [1, 10000], got " +
                     std::to_string(job.seeds_per_evaluation));
  }
  if (const toml::node* n = root.get("terrains")) {
    const toml::array* arr = n->as_array();
    if (arr == nullptr || arr->empty()) {
      throw InputError(Where(origin, "terrains") + ": expected a non-empty array of \"rigid\" or kN/m");
    }
    job.terrains.clear();
    job.terrains_given = true;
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
    if (s->get("adaptive_cost_se")) {
      throw InputError(Where(origin, "search.adaptive_cost_se") +
                       ": renamed adaptive_difference_se (the threshold is now on the standard "
                       "error of the paired cost difference to the incumbent, not of the "
                       "evaluation's own cost)");
    }
    CheckKeys(*s,
              {"initial_radius", "min_radius", "parallel_candidates", "adaptive_seeds_max",
               "adaptive_difference_se", "seed_key"},
              origin, "search");
    if (const toml::node* n = s->get("seed_key")) {
      const auto v = n->value<int64_t>();
      if (!v || *v < 0) throw InputError(Where(origin, "search.seed_key") + ": expected an integer >= 0");
      job.seed_key = static_cast<uint64_t>(*v);
      job.seed_key_given = true;
    }
    Get(*s, "adaptive_seeds_max", &job.adaptive_seeds_max, origin, "search.");
    Get(*s, "adaptive_difference_se", &job.adaptive_difference_se, origin, "search.");
    if (s->get("adaptive_seeds_max") || s->get("adaptive_difference_se")) {
      if (!s->get("adaptive_seeds_max") || !s->get("adaptive_difference_se")) {
        throw InputError(Where(origin, "search.adaptive_seeds_max/adaptive_difference_se") +
                         ": noise-adaptive seeds need both keys");
      }
      if (job.adaptive_seeds_max < job.seeds_per_evaluation || job.adaptive_seeds_max > 10000) {
        throw InputError(Where(origin, "search.adaptive_seeds_max") +
                         ": must be in [seeds_per_evaluation, 10000], got " +
                         std::to_string(job.adaptive_seeds_max));
      }
      if (!(job.adaptive_difference_se > 0) || !std::isfinite(job.adaptive_difference_se)) {
        throw InputError(Where(origin, "search.adaptive_difference_se") + ": must be a number > 0");
      }
    }
    Get(*s, "initial_radius", &job.search_initial_radius, origin, "search.");
    Get(*s, "min_radius", &job.search_min_radius, origin, "search.");
    Get(*s, "parallel_candidates", &job.parallel_candidates, origin, "search.");
    if (job.parallel_candidates < 1 || job.parallel_candidates > 256) {
      throw InputError(Where(origin, "search.parallel_candidates") + ": must be in [1, 256], got " +
                       std::to_string(job.parallel_candidates));
    }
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
    CheckKeys(*s, {"optimum", "noise_sd", "noise_correlation", "evaluation_delay_s"}, origin,
              "synthetic");
    Get(*s, "noise_sd", &job.synthetic_noise_sd, origin, "synthetic.");
    Get(*s, "noise_correlation", &job.synthetic_noise_correlation, origin, "synthetic.");
    if (!(job.synthetic_noise_correlation >= 0 && job.synthetic_noise_correlation <= 10)) {
      throw InputError(Where(origin, "synthetic.noise_correlation") +
                       ": must be in [0, 10] (fraction of each range; 0: independent noise)");
    }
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
  // A rollout too short for a weighted metric would give it no value, and
  // the cost would read it as 0: refused before anything runs.
  if (job.source == GaitSourceKind::kSimulated && !WeightedMetricNames(job.weights).empty()) {
    const int needed = MinRolloutStrides(job.weights);
    if (job.strides < needed) {
      throw InputError(Where(origin, "simulation.strides") + ": " + std::to_string(job.strides) +
                       " strides cannot give every weighted metric (" +
                       WeightedMetricNames(job.weights).front() + ", ...) under the stride rule (" +
                       gait::StrideRuleText(gait::AnalysisOptions{}.strides) + "); at least " +
                       std::to_string(needed) + " needed, or give the metrics weight 0 in [weights]");
    }
  }
  return job;
}

TuneJob ReadTuneJob(const fs::path& path) {
  return ParseTuneJob(datasets::ReadFile(path), path);
}

}  // namespace ankletune::tuning
