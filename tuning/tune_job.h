// A tuning job: what `ankletune tune JOB.toml` reads, runs and writes.
//
// Job file (TOML; every key is checked, unknown keys are errors):
//
//   source = "simulated"          # simulated | logged | synthetic
//   evaluations = 40              # budget per optimisation
//   wall_time_s = 1200            # stop (with the best point) after this
//   seeds_per_evaluation = 3      # common random numbers across candidates
//   fresh_seeds = 3               # re-measurement of the result on new seeds
//                                 # (default: FreshSeedCountFor — 3 on one
//                                 # machine's <= 2 workers, >= 16 on more)
//   fresh_seed_key = 12345        # draws the fresh seeds (default: the hash
//                                 # of the job file's text)
//   share_across_terrains = false # one parameter set for all terrains
//   terrains = ["63", "25"]       # kN/m, or "rigid"
//   [subject]   id, mass_kg, leg_length_m
//   [variables.K_d_nm_per_deg]  lower, upper, start   (also K, B_d_nms_per_deg,
//               equilibrium_offset_deg: switchable, simulated source only)
//   [weights]   lambda_s_ml … lambda_l_vt, mos_ml_deficit, mos_ap_deficit,
//               quasi_stiffness_tracking, regularisation, fall_penalty
//   [constraints] mos_ml_at_least_tc (bool), peak_motor_power_w_max,
//               ankle_angle_min_deg, ankle_angle_max_deg
//   [simulation] strides, speed_m_per_s             (source = simulated)
//   [analysis]  lyapunov_normalisation = "run" | "stride"  (gait/stride_normalise.h;
//               default "run", as `ankletune analyze`)
//   [search]    initial_radius, min_radius          (trust region, as fractions
//               of each variable's range; defaults 0.25, 0.05)
//               parallel_candidates (points evaluated per iteration: the
//               model's candidate and geometry points; default 2, 1-256).
//               The result depends on it, never on -j or the MPI ranks.
//               adaptive_seeds_max, adaptive_difference_se (noise-adaptive
//               seeds, rollout_evaluation.h: an evaluation whose paired cost
//               difference to the incumbent has a standard error above
//               adaptive_difference_se gets seeds_per_evaluation more seeds,
//               and the incumbent with it, up to adaptive_seeds_max;
//               history[].metrics records seeds_used, cost_se and
//               difference_se). Off unless both are given.
//               seed_key (integer >= 0): draws the tuning seeds (tuning_seeds.h;
//               default: the key of the fresh seeds), recorded in result.json.
//   [logged]    sessions = [dirs…]                  (source = logged)
//   [synthetic] optimum = […], noise_sd, noise_correlation, evaluation_delay_s
//               (source = synthetic: a noisy bowl with a known optimum, for checks
//               and demos; noise_correlation > 0: smooth noise, synthetic_cost.h;
//               the delay is per rollout, i.e. per seed; with `terrains`
//               given, one run per terrain, each with its own noise, all
//               on the pool at once as simulated terrains are)
//
// Paths in the job are relative to the job file's directory.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "gait/stride_normalise.h"
#include "tuning/stability_cost.h"
#include "tuning/trust_region.h"

namespace ankletune::tuning {

enum class GaitSourceKind { kSimulated, kLogged, kSynthetic };

struct TuningVariable {
  std::string name;   // K_d_nm_per_deg | K | B_d_nms_per_deg
  double lower = 0, upper = 0, start = 0;
};

struct TuneJob {
  std::filesystem::path job_file;
  // FNV-1a 64 (datasets/content_hash.h) of the job file's bytes as parsed:
  // result.json `job_sha`, so a result names the exact job it ran; also the
  // fresh seeds' default key.
  std::string job_hash;
  GaitSourceKind source = GaitSourceKind::kSimulated;
  int evaluations = 40;
  double wall_time_s = std::numeric_limits<double>::infinity();
  int seeds_per_evaluation = 3;
  int fresh_seeds = 3;
  bool fresh_seeds_given = false;   // false: FreshSeedCountFor's default
  bool share_across_terrains = false;
  std::vector<std::string> terrains{"63", "25"};
  // Synthetic jobs run one search per terrain only when the job lists them
  // (the bowl's noise then depends on the terrain); otherwise one
  // "synthetic" run.
  bool terrains_given = false;
  std::string subject_id = "S1";
  double mass_kg = 59.0;
  double leg_length_m = 0.9;
  std::vector<TuningVariable> variables;
  StabilityWeights weights;
  bool mos_ml_at_least_tc = false;
  double peak_motor_power_w_max = 250.0;
  double ankle_angle_min_deg = -std::numeric_limits<double>::infinity();
  double ankle_angle_max_deg = std::numeric_limits<double>::infinity();
  int strides = 200;
  double speed_m_per_s = 0.65;
  std::vector<std::filesystem::path> logged_sessions;
  std::vector<double> synthetic_optimum;
  double synthetic_noise_sd = 0.0;
  double synthetic_noise_correlation = 0.0;  // fraction of the range; 0: independent
  double synthetic_delay_s = 0.0;   // makes each evaluation take this long
  // How each rollout's (or logged trial's) CoM velocity is time-normalised
  // before its Lyapunov exponents.
  gait::TimeNormalisation lyapunov_normalisation = gait::TimeNormalisation::kRun;
  // The trust region's first and smallest radius in the unit box; the first
  // design spans ±initial_radius around the start (TrustRegionOptions).
  double search_initial_radius = TrustRegionOptions{}.initial_radius;
  double search_min_radius = TrustRegionOptions{}.min_radius;
  int parallel_candidates = 1 + TrustRegionOptions{}.extra_points_per_iteration;
  int adaptive_seeds_max = 0;       // 0: off
  double adaptive_difference_se = 0.0;
  uint64_t fresh_seed_key = 0;
  bool fresh_seed_key_given = false;
  // Draws the tuning seeds (tuning_seeds.h); default: the fresh seeds' key.
  uint64_t seed_key = 0;
  bool seed_key_given = false;
};

// How many fresh seeds a job re-measures on with `workers` rollout workers
// and `tasks_per_seed` rollouts per fresh seed (references × terrains): the
// job's fresh_seeds when given; otherwise 3 on up to 2 workers (one machine,
// today's default) and max(16, ⌈workers / tasks_per_seed⌉) on more (a cluster:
// p-values need the seeds, and the re-measurement then fills every worker).
// `rule` says which, in words that do not name the worker count when it did
// not matter, so -j 1 and -j 2 write the same result.json.
struct FreshSeedCount {
  int count = 0;
  std::string rule;
};
FreshSeedCount FreshSeedCountFor(const TuneJob& job, int workers, int tasks_per_seed);
// The default rule in words (error messages, result.json).
std::string FreshSeedDefaultRule();

// Reads and validates a job file; throws datasets::InputError naming the
// file, the key and the allowed values.
TuneJob ReadTuneJob(const std::filesystem::path& path);
TuneJob ParseTuneJob(const std::string& toml_text, const std::filesystem::path& origin);

// The fields result.json carries besides runs[] (tuning/README.md
// "result.json"): tool_version, job_file, job_sha, source, stride_rule,
// lyapunov_normalisation, search; and, for a job of exactly one run, that
// run's optimum / cost / ipopt_status mirrored at the top level. A job of
// several runs (one per terrain) has no top-level optimum: each terrain's
// is in runs[], listed by terrain in `optima`.
void AddResultHeader(const TuneJob& job, nlohmann::json* result);

// The controller a rollout runs.
struct ControllerSetting {
  bool admittance = true;          // false: the tibia controller (baseline)
  double k_d_nm_per_deg = 15.0;
  double feedback_gain_k = 0.45;
  double b_d_nms_per_deg = 0.0;
  // Added to the AC's equilibrium q_e (carried by the gait LUT,
  // controllers::ShiftGaitReference).
  double equilibrium_offset_deg = 0.0;
};

// One gait rollout (a simulation, or an analysis of a logged trial) reduced
// to metrics. Thread-safe; deterministic in its arguments.
using RolloutFunction = std::function<GaitMetrics(const ControllerSetting&,
                                                  const std::string& terrain, uint64_t seed)>;

// After each finished evaluation (rank 0 / the calling thread).
struct TuneProgress {
  std::string terrain;
  TrustRegionProgress search;   // evaluations_done counts evaluations taken from disk too
  double eta_s = -1.0;          // from the rate of the evaluations computed by this run
  int workers = 1;
};

class RolloutPool;

struct TuneRunOptions {
  std::filesystem::path out_dir;
  int threads = 1;
  bool resume = false;
  std::function<void(const TuneProgress&)> progress;
  // Overrides the simulated source (tests). Required when the job's source
  // is simulated and no simulator is linked in.
  RolloutFunction rollout;
  // Where rollouts run (MPI ranks: mpi_pool.h); default: `threads` threads
  // running JobRollout(job, rollout).
  RolloutPool* pool = nullptr;
};

// The rollout of one task for the job's source: `simulated` for source =
// simulated, the synthetic bowl (per seed) for source = synthetic.
RolloutFunction JobRollout(const TuneJob& job, const RolloutFunction& simulated);

// Runs the job and writes out_dir/result.json and out_dir/evaluations/.
// Returns result.json's content. Throws InputError for bad inputs.
nlohmann::json RunTuneJob(const TuneJob& job, const TuneRunOptions& options);

// Throws std::runtime_error naming the terrains whose tuned set made the
// walker fall on a fresh seed (run.tuned_falls_on_fresh_seeds > 0): such a
// set is not exported. During the search a fall marks the evaluation
// infeasible (trust_region.h); fresh seeds can still find one the tuning
// seeds missed.
void ThrowIfTunedSetFell(const nlohmann::json& result);

// Throws std::runtime_error when a run's history holds evaluations and none
// succeeded (every cost failed): its "optimum" is only the start point.
void ThrowIfEveryEvaluationFailed(const nlohmann::json& result);

// Maps a parameter vector (job.variables order) to a controller setting.
ControllerSetting SettingFromVector(const TuneJob& job, const std::vector<double>& x);

}  // namespace ankletune::tuning
