#include "tuning/tune_job.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"

namespace ankletune::tuning {
namespace {
namespace fs = std::filesystem;

constexpr const char* kSyntheticJob = R"(
source = "synthetic"
evaluations = 40
seeds_per_evaluation = 1
terrains = ["63"]
[variables.K_d_nm_per_deg]
lower = 5
upper = 25
start = 15
[variables.K]
lower = 0.1
upper = 0.9
start = 0.45
[variables.B_d_nms_per_deg]
lower = 0
upper = 0.05
start = 0
[synthetic]
optimum = [12.5, 0.3, 0.03]
noise_sd = 0.002
)";

std::string ErrorOf(const std::string& text) {
  try {
    ParseTuneJob(text, "job.toml");
  } catch (const datasets::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TuneJobTest, ParsesAFullJob) {
  const TuneJob job = ParseTuneJob(kSyntheticJob, "dir/job.toml");
  EXPECT_EQ(job.source, GaitSourceKind::kSynthetic);
  ASSERT_EQ(job.variables.size(), 3u);
  EXPECT_EQ(job.variables[0].name, "K_d_nm_per_deg");
  EXPECT_DOUBLE_EQ(job.variables[1].start, 0.45);
  EXPECT_EQ(job.terrains, std::vector<std::string>{"63"});
  EXPECT_DOUBLE_EQ(job.search_initial_radius, 0.25);  // TrustRegionOptions' default
  const TuneJob wide =
      ParseTuneJob(std::string(kSyntheticJob) + "\n[search]\ninitial_radius = 0.5\nmin_radius = 0.02\n",
                   "dir/job.toml");
  EXPECT_DOUBLE_EQ(wide.search_initial_radius, 0.5);
  EXPECT_DOUBLE_EQ(wide.search_min_radius, 0.02);
  EXPECT_EQ(job.lyapunov_normalisation, gait::TimeNormalisation::kRun);
  const TuneJob by_stride = ParseTuneJob(
      std::string(kSyntheticJob) + "\n[analysis]\nlyapunov_normalisation = \"stride\"\n", "job.toml");
  EXPECT_EQ(by_stride.lyapunov_normalisation, gait::TimeNormalisation::kPerStride);
}

// The shipped example of a simulated paper-scale job reads as documented.
TEST(TuneJobTest, SimulatedExampleJobReads) {
  const TuneJob job = ReadTuneJob(std::filesystem::path(ANKLETUNE_SOURCE_DIR) /
                                  "examples/tune_simulated.toml");
  EXPECT_EQ(job.source, GaitSourceKind::kSimulated);
  EXPECT_EQ(job.terrains, (std::vector<std::string>{"63", "25"}));
  ASSERT_EQ(job.variables.size(), 3u);
  EXPECT_EQ(job.evaluations, 30);
  EXPECT_EQ(job.strides, 200);
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(job.weights.lambda_l[d], 0.0);
    EXPECT_EQ(job.weights.lambda_s[d], 1.0);
  }
  EXPECT_EQ(job.lyapunov_normalisation, gait::TimeNormalisation::kPerStride);
}

TEST(TuneJobTest, BadJobsAreRefusedNamingTheKey) {
  std::string empty_bounds = kSyntheticJob;
  empty_bounds.replace(empty_bounds.find("upper = 25"), 10, "upper = 5");
  struct Case {
    std::string job;
    const char* message;  // a fragment of the expected error
  };
  const std::vector<Case> cases = {
      {std::string(kSyntheticJob) + "\nbogus = 1\n", "bogus: unknown key"},
      {empty_bounds, "variables.K_d_nm_per_deg.lower/upper: empty bounds"},
      {"source = \"simulated\"\n[weights]\nlambda_s_ml = 0\nlambda_s_ap = 0\n"
       "lambda_s_vt = 0\nlambda_l_ml = 0\nlambda_l_ap = 0\nlambda_l_vt = 0\n"
       "mos_ml_deficit = 0\nmos_ap_deficit = 0\n[variables.K]\nlower = 0.1\nupper = 0.9\n",
       "all stability weights are zero"},
      {"source = \"logged\"\n[logged]\nsessions = [\"/no/such/session\"]\n"
       "[variables.K]\nlower = 0.1\nupper = 0.9\n",
       "is not a session directory"},
      {"source = \"simulated\"\n[variables.K_d_nm_per_deg]\nlower = 1\nupper = 90\n", "device range"},
      {"source = \"logged\"\n[logged]\nsessions = [\"/no/such/session\"]\n"
       "[variables.equilibrium_offset_deg]\nlower = -2\nupper = 2\n",
       "variables.equilibrium_offset_deg: source = logged cannot tune it"},
      {"source = \"simulated\"\n[variables.equilibrium_offset_deg]\nlower = -12\nupper = 2\n",
       "device range"},
      {"source = \"simulated\"\n", "variables"},
      {"source = \"magic\"\n", "not one of"},
      {"terrains = [\"soft\"]\n", "'soft'"},
      {"evaluations = [\n", "job.toml:"},
      {std::string(kSyntheticJob) + "\n[search]\ninitial_radius = 0.8\n", "search: radii must"},
      {std::string(kSyntheticJob) + "\n[search]\nmin_radius = 0.3\n", "search: radii must"},
      {std::string(kSyntheticJob) + "\n[search]\nstep = 1\n", "search.step: unknown key"},
      {std::string(kSyntheticJob) + "\n[analysis]\nlyapunov_normalisation = \"global\"\n",
       "analysis.lyapunov_normalisation: 'global' is neither"},
  };
  for (const Case& c : cases) {
    const std::string error = ErrorOf(c.job);
    EXPECT_NE(error.find(c.message), std::string::npos) << "expected '" << c.message << "' in: " << error;
  }
}

TEST(TuneJobTest, SyntheticJobFindsTheKnownOptimum) {
  const TuneJob job = ParseTuneJob(kSyntheticJob, "job.toml");
  const fs::path out = fs::temp_directory_path() / ("ankletune_tune_synth_" + std::to_string(getpid()));
  fs::remove_all(out);
  TuneRunOptions opt;
  opt.out_dir = out;
  opt.threads = 2;
  const nlohmann::json r = RunTuneJob(job, opt);
  const double kd = r["optimum"]["K_d_nm_per_deg"].get<double>();
  const double k = r["optimum"]["K"].get<double>();
  const double bd = r["optimum"]["B_d_nms_per_deg"].get<double>();
  EXPECT_NEAR(kd, 12.5, 0.01 * 20);
  EXPECT_NEAR(k, 0.3, 0.01 * 0.8);
  EXPECT_NEAR(bd, 0.03, 0.01 * 0.05);
  EXPECT_TRUE(fs::exists(out / "result.json"));
  EXPECT_LE(r["runs"][0]["evaluations"].get<int>(), 40);
}

// [search] initial_radius reaches the search: the first design spans
// start ± radius × range, so 0.25 puts K_d at 10-20 (start 15, range 5-25)
// and 0.5 the whole 5-25.
TEST(TuneJobTest, InitialRadiusSetsTheFirstDesignsSpan) {
  for (const double radius : {0.25, 0.5}) {
    std::string text = kSyntheticJob;
    // The first design: the start and the 2n axial points.
    text.replace(text.find("evaluations = 40"), 16, "evaluations = 7");
    text += "\n[search]\ninitial_radius = " + std::to_string(radius) + "\n";
    const TuneJob job = ParseTuneJob(text, "job.toml");
    const fs::path out = fs::temp_directory_path() / ("ankletune_tune_radius_" + std::to_string(getpid()));
    fs::remove_all(out);
    TuneRunOptions opt;
    opt.out_dir = out;
    const nlohmann::json r = RunTuneJob(job, opt);
    double lo = 1e9, hi = -1e9;
    for (const auto& h : r["runs"][0]["history"]) {
      lo = std::min(lo, h["K_d_nm_per_deg"].get<double>());
      hi = std::max(hi, h["K_d_nm_per_deg"].get<double>());
    }
    EXPECT_NEAR(lo, 15.0 - radius * 20.0, 1e-9) << radius;
    EXPECT_NEAR(hi, 15.0 + radius * 20.0, 1e-9) << radius;
    EXPECT_DOUBLE_EQ(r["search"]["initial_radius"].get<double>(), radius);
    fs::remove_all(out);
  }
}

// A fake gait source with a known best K_d per terrain; the TC baseline is
// worse everywhere. Checks the whole rollout job: baselines, re-measurement
// on fresh seeds, tuned cost below TC and the paper's AC settings.
GaitMetrics FakeRollout(const ControllerSetting& s, const std::string& terrain, uint64_t seed) {
  const double best_kd = terrain == "25" ? 11.0 : 17.0;
  const double noise = 0.002 * std::sin(static_cast<double>(seed) * 12.9898);
  GaitMetrics m;
  const double z = s.admittance ? (s.k_d_nm_per_deg - best_kd) / 20.0 : 0.6;
  const double b = s.admittance ? s.b_d_nms_per_deg / 0.05 - 0.2 : 0.5;
  for (const char* d : {"ml", "ap", "vt"}) {
    m[std::string("lambda_s_") + d] = 7.0 * (1.0 + z * z + 0.3 * b * b) + noise;
    m[std::string("lambda_l_") + d] = 0.3 * (1.0 + 0.5 * z * z) + noise;
  }
  m["mos_ml_left_mm"] = 20.0 * (1.0 - z * z);
  m["mos_ml_right_mm"] = 20.0 * (1.0 - z * z);
  // Every weighted metric must be there (a missing one fails the
  // evaluation); the AP margins equal the baseline's: no deficit.
  m["mos_ap_left_mm"] = m["mos_ap_right_mm"] = 30.0;
  return m;
}

TEST(TuneJobTest, RolloutJobBeatsBaselineAndPaperSettingsOnFreshSeeds) {
  const std::string text = R"(
source = "simulated"
evaluations = 30
seeds_per_evaluation = 2
fresh_seeds = 2
terrains = ["63", "25"]
[variables.K_d_nm_per_deg]
lower = 5
upper = 25
start = 15
[variables.B_d_nms_per_deg]
lower = 0
upper = 0.05
start = 0
[weights]
regularisation = 0
)";
  const TuneJob job = ParseTuneJob(text, "job.toml");
  const fs::path out = fs::temp_directory_path() / ("ankletune_tune_fake_" + std::to_string(getpid()));
  fs::remove_all(out);
  TuneRunOptions opt;
  opt.out_dir = out;
  opt.threads = 2;
  opt.rollout = FakeRollout;
  const nlohmann::json r = RunTuneJob(job, opt);
  ASSERT_EQ(r["runs"].size(), 2u);
  const double expected_kd[2] = {17.0, 11.0};
  for (int i = 0; i < 2; ++i) {
    const auto& run = r["runs"][i];
    EXPECT_NEAR(run["optimum"]["K_d_nm_per_deg"].get<double>(), expected_kd[i], 0.4);
    const auto& c = run["cost"];
    for (const char* other : {"tc", "ac10", "ac15", "ac20"}) {
      EXPECT_LT(c["tuned"].get<double>(), c[other].get<double>()) << other;
    }
  }
}

// The walker falls with any K_d above 21 N·m/deg although the cost keeps
// falling to K_d = 24; with `fall_on_fresh`, every admittance setting also
// falls on the fresh seeds.
GaitMetrics FallingRollout(const ControllerSetting& s, const std::string& terrain, uint64_t seed,
                           bool fall_on_fresh) {
  GaitMetrics m;
  const double z = s.admittance ? (s.k_d_nm_per_deg - 24.0) / 20.0 : 0.6;
  for (const char* d : {"ml", "ap", "vt"}) {
    m[std::string("lambda_s_") + d] = 7.0 * (1.0 + z * z);
    m[std::string("lambda_l_") + d] = 0.3;
  }
  m["mos_ml_left_mm"] = m["mos_ml_right_mm"] = 20.0;
  m["mos_ap_left_mm"] = m["mos_ap_right_mm"] = 30.0;
  const bool fresh = seed >= 900000;  // tune_job.cpp's fresh seeds
  m["fell"] = s.admittance && (s.k_d_nm_per_deg > 21.0 || (fall_on_fresh && fresh)) ? 1.0 : 0.0;
  (void)terrain;
  return m;
}

constexpr const char* kFallingJob = R"(
source = "simulated"
evaluations = 24
seeds_per_evaluation = 2
fresh_seeds = 2
terrains = ["63"]
[variables.K_d_nm_per_deg]
lower = 5
upper = 30
start = 15
)";

// The falling job run to its end in a fresh directory.
nlohmann::json RunFallingJob(const char* dir_name, bool fall_on_fresh) {
  const TuneJob job = ParseTuneJob(kFallingJob, "falling.toml");
  const fs::path out = fs::temp_directory_path() / (std::string(dir_name) + "_" + std::to_string(getpid()));
  fs::remove_all(out);
  TuneRunOptions opt;
  opt.out_dir = out;
  opt.rollout = [fall_on_fresh](const ControllerSetting& s, const std::string& t, uint64_t seed) {
    return FallingRollout(s, t, seed, fall_on_fresh);
  };
  const nlohmann::json r = RunTuneJob(job, opt);
  fs::remove_all(out);
  return r;
}

TEST(TuneJobTest, SearchStaysOffTheSettingsThatFall) {
  const nlohmann::json r = RunFallingJob("ankletune_tune_falling", false);
  const auto& run = r["runs"][0];
  const double k_d = run["optimum"]["K_d_nm_per_deg"].get<double>();
  EXPECT_LE(k_d, 21.0) << run["history"].dump() << run["stop_reason"];
  EXPECT_GT(k_d, 19.0);  // the cost falls all the way to the cliff
  EXPECT_EQ(run["tuned_falls_on_fresh_seeds"].get<int>(), 0);
  EXPECT_NO_THROW(ThrowIfTunedSetFell(r));
  int falls_met = 0;
  for (const auto& e : run["history"]) falls_met += e.value("infeasible", false) ? 1 : 0;
  EXPECT_GT(falls_met, 0) << "the search never met the cliff: the test tests nothing";
}

TEST(TuneJobTest, TunedSetThatFallsOnFreshSeedsIsNotExported) {
  const nlohmann::json r = RunFallingJob("ankletune_tune_falling_fresh", true);
  EXPECT_EQ(r["runs"][0]["tuned_falls_on_fresh_seeds"].get<int>(), 2);
  try {
    ThrowIfTunedSetFell(r);
    ADD_FAILURE() << "a tuned set that fell was accepted for export";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("fell in 2 of its fresh-seed trials"), std::string::npos)
        << e.what();
  }
}

// The equilibrium offset is a variable like the others: a rollout whose
// gait is best 2 deg above the calibrated equilibrium (and at K_d 17) is
// tuned there, and the reference AC settings are measured without it.
TEST(TuneJobTest, EquilibriumOffsetIsTunedWhenSwitchedOn) {
  const TuneJob job = ParseTuneJob(R"(
source = "simulated"
evaluations = 30
seeds_per_evaluation = 2
fresh_seeds = 2
terrains = ["63"]
[variables.K_d_nm_per_deg]
lower = 5
upper = 25
start = 15
[variables.equilibrium_offset_deg]
lower = -4
upper = 4
start = 0
)", "offset.toml");
  const fs::path out = fs::temp_directory_path() / ("ankletune_tune_offset_" + std::to_string(getpid()));
  fs::remove_all(out);
  TuneRunOptions opt;
  opt.out_dir = out;
  opt.rollout = [](const ControllerSetting& s, const std::string& terrain, uint64_t seed) {
    GaitMetrics m = FakeRollout(s, terrain, seed);
    const double o = s.admittance ? (s.equilibrium_offset_deg - 2.0) / 8.0 : 0.5;
    for (const char* d : {"ml", "ap", "vt"}) m[std::string("lambda_s_") + d] += 7.0 * o * o;
    return m;
  };
  const nlohmann::json r = RunTuneJob(job, opt);
  fs::remove_all(out);
  const auto& run = r["runs"][0];
  EXPECT_NEAR(run["optimum"]["equilibrium_offset_deg"].get<double>(), 2.0, 0.15);
  EXPECT_NEAR(run["optimum"]["K_d_nm_per_deg"].get<double>(), 17.0, 0.4);
  EXPECT_FALSE(run["metrics"]["ac20"]["setting"].contains("equilibrium_offset_deg"));
  EXPECT_NEAR(run["metrics"]["tuned"]["setting"]["equilibrium_offset_deg"].get<double>(), 2.0, 0.15);
}

// kill -9 in the middle of a job, then --resume: same result as a job that
// ran through, and the finished evaluations are not repeated.
TEST(TuneJobTest, KilledJobResumesToTheSameResult) {
  const fs::path bin = fs::path(ANKLETUNE_BINARY_DIR) / "app" / "ankletune";
  if (!fs::exists(bin)) GTEST_SKIP() << "ankletune binary not built at " << bin;
  const fs::path dir = fs::temp_directory_path() / ("ankletune_tune_kill_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Slow evaluations so the kill lands mid-job: a larger budget.
  std::string text = std::string(kSyntheticJob) + "evaluation_delay_s = 0.02\n";
  datasets::WriteFileAtomic(dir / "job.toml", text);

  auto run = [&](const fs::path& out, bool resume) {
    std::string cmd = bin.string() + " tune " + (dir / "job.toml").string() + " --out " +
                      out.string() + " -q" + (resume ? " --resume" : "") + " > /dev/null 2>&1";
    return std::system(cmd.c_str());
  };
  ASSERT_EQ(run(dir / "whole", false), 0);
  const auto whole = nlohmann::json::parse(datasets::ReadFile(dir / "whole" / "result.json"));

  // Start, wait until some evaluations are checkpointed, kill -9.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl(bin.c_str(), bin.c_str(), "tune", (dir / "job.toml").c_str(), "--out",
          (dir / "killed").c_str(), "-q", static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path evals = dir / "killed" / "evaluations";
  for (int i = 0; i < 2000; ++i) {
    size_t n = 0;
    if (fs::exists(evals)) {
      for (const auto& e : fs::directory_iterator(evals)) n += e.path().extension() == ".json";
    }
    if (n >= 5) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  const bool finished_before_kill = fs::exists(dir / "killed" / "result.json");
  ASSERT_NE(run(dir / "killed", false), 0) << "a second run without --resume must refuse";
  ASSERT_EQ(run(dir / "killed", true), 0);
  const auto resumed = nlohmann::json::parse(datasets::ReadFile(dir / "killed" / "result.json"));
  EXPECT_EQ(resumed["optimum"], whole["optimum"]);
  if (!finished_before_kill) {
    const auto resume = nlohmann::json::parse(datasets::ReadFile(dir / "killed" / "resume.json"));
    EXPECT_GT(resume["runs"][0]["reused_evaluations"].get<int>(), 0);
  }
}

}  // namespace
}  // namespace ankletune::tuning

namespace ankletune::tuning {
namespace {

// The cost's λ terms are relative to the TC baseline, but a baseline λ_L
// near zero must not blow a small difference up into the whole cost.
TEST(StabilityCostTest, LambdaTermsAreRelativeToTheBaselineWithAFloor) {
  StabilityWeights w;
  w.mos_ml_deficit = w.mos_ap_deficit = 0.0;
  w.regularisation = 0.0;
  for (int d = 0; d < 3; ++d) w.lambda_s[d] = w.lambda_l[d] = 0.0;
  w.lambda_s[0] = 1.0;
  GaitMetrics ref{{"lambda_s_ml", 8.0}, {"lambda_l_ml", 0.001}};
  GaitMetrics m{{"lambda_s_ml", 6.0}, {"lambda_l_ml", 0.02}};
  EXPECT_DOUBLE_EQ(StabilityCost(m, ref, w, 15.0, {}, {}), 6.0 / 8.0);
  w.lambda_s[0] = 0.0;
  w.lambda_l[0] = 1.0;
  EXPECT_DOUBLE_EQ(StabilityCost(m, ref, w, 15.0, {}, {}), 0.02 / 0.05);
  // MOS deficit: only a shortfall against the baseline costs.
  w.lambda_l[0] = 0.0;
  w.mos_ml_deficit = 1.0;
  GaitMetrics mos_ref{{"mos_ml_left_mm", 20.0}, {"mos_ml_right_mm", 20.0}};
  GaitMetrics mos{{"mos_ml_left_mm", 15.0}, {"mos_ml_right_mm", 30.0}};
  EXPECT_DOUBLE_EQ(StabilityCost(mos, mos_ref, w, 15.0, {}, {}), 0.25);
}

// Smooth synthetic noise: the key is read, and a negative correlation is
// refused naming the key and the allowed range.
TEST(TuneJobTest, SyntheticNoiseCorrelationIsReadAndChecked) {
  std::string text = kSyntheticJob;
  text += "noise_correlation = 0.2\n";
  EXPECT_EQ(ParseTuneJob(text, "job.toml").synthetic_noise_correlation, 0.2);
  text = kSyntheticJob;
  text += "noise_correlation = -0.1\n";
  const std::string error = ErrorOf(text);
  EXPECT_NE(error.find("synthetic.noise_correlation"), std::string::npos) << error;
  EXPECT_NE(error.find("[0, 10]"), std::string::npos) << error;
}

}  // namespace
}  // namespace ankletune::tuning

namespace ankletune::tuning {
namespace {

// result.json names its job by the FNV-1a 64 of the job file's bytes
// (computed here from the published constants), and only a one-run job
// mirrors its run at the top level.
TEST(TuneResultHeader, JobHashAndTopLevelFieldsOnlyForOneRun) {
  const std::string text = kSyntheticJob;
  const TuneJob job = ParseTuneJob(text, "header.toml");
  uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  char hex[17];
  std::snprintf(hex, sizeof(hex), "%016llx", static_cast<unsigned long long>(h));
  nlohmann::json one;
  one["runs"] = nlohmann::json::array({{{"terrains", {"63"}}, {"optimum", {{"K_d_nm_per_deg", 14.0}}}, {"cost", {{"tuned", 2.8}}}}});
  AddResultHeader(job, &one);
  EXPECT_EQ(one["job_sha"], hex);
  EXPECT_EQ(one["job_hash_algorithm"], "fnv1a64");
  EXPECT_EQ(one["optimum"]["K_d_nm_per_deg"], 14.0);
  EXPECT_EQ(one["cost"]["tuned"], 2.8);
  EXPECT_TRUE(one["stride_rule"]["drop_first_auto"].get<bool>());
  nlohmann::json two;
  two["runs"] = nlohmann::json::array({{{"terrains", {"63"}}, {"optimum", {{"K_d_nm_per_deg", 14.0}}}},
                                       {{"terrains", {"25"}}, {"optimum", {{"K_d_nm_per_deg", 18.0}}}}});
  AddResultHeader(job, &two);
  EXPECT_FALSE(two.contains("optimum"));  // not the first run's alone
  EXPECT_FALSE(two.contains("cost"));
  ASSERT_EQ(two["optima"].size(), 2u);
  EXPECT_EQ(two["optima"][1]["terrains"][0], "25");
  EXPECT_EQ(two["optima"][1]["optimum"]["K_d_nm_per_deg"], 18.0);
}

}  // namespace
}  // namespace ankletune::tuning
