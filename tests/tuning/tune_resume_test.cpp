// Resuming a killed tuning job, and metrics that cannot be computed.
//
// The checkpoint store knows its record kinds (a TC baseline is not read as
// an evaluation); the built `ankletune tune` is killed with SIGKILL at
// pseudo-random instants (a fixed seed, ANKLETUNE_KILL_SEED for others) on
// simulated and logged jobs over both compliant terrains
// and, resumed, writes a result.json identical byte for byte to an
// uninterrupted run's. A weighted metric the rollouts cannot give refuses
// the job before it runs (too few strides) or fails the evaluation; it is
// never read as a cheap zero.
#include <gtest/gtest.h>

#include <signal.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "tuning/evaluation.h"
#include "tuning/sim_rollout.h"
#include "tuning/stability_cost.h"
#include "tuning/tune_job.h"

namespace ankletune::tuning {
namespace {

namespace fs = std::filesystem;
using datasets::InputError;

const fs::path kBinary = fs::path(ANKLETUNE_BINARY_DIR) / "app" / "ankletune";

fs::path TestDir() {
  const fs::path d = fs::path(ANKLETUNE_BINARY_DIR) / "test_tmp" /
                     ("tune_resume_" +
                      std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(EvaluationStoreKinds, BaselineRecordsAreNotReadAsEvaluations) {
  const fs::path dir = TestDir();
  {
    EvaluationStore store(dir, false);
    Evaluation e;
    e.x = {15.0};
    e.seeds = {7};
    e.cost = 1.25;
    e.metrics = {{"lambda_s_ml", 0.5}};
    store.Record(e);
    store.RecordBaseline("tuning_63", {7}, {{"lambda_s_ml", 0.75}});
  }
  // A baseline as versions before record kinds wrote it: no "kind".
  datasets::WriteFileAtomic(dir / "evaluations" / "baseline_tuning_25.json",
                            R"({"terrain": "25", "seeds": [7], "metrics": {"lambda_s_ml": 0.5}})");
  EvaluationStore resumed(dir, true);
  EXPECT_EQ(resumed.size(), 1u);
  ASSERT_TRUE(resumed.Find({15.0}, {7}).has_value());
  EXPECT_EQ(resumed.Find({15.0}, {7})->cost, 1.25);
  ASSERT_TRUE(resumed.FindBaseline("tuning_63", {7}).has_value());
  EXPECT_EQ(resumed.FindBaseline("tuning_63", {7})->at("lambda_s_ml"), 0.75);
  ASSERT_TRUE(resumed.FindBaseline("tuning_25", {7}).has_value());
  EXPECT_FALSE(resumed.FindBaseline("tuning_63", {8}).has_value()) << "other seeds, other baseline";

  datasets::WriteFileAtomic(dir / "evaluations" / "odd.json", R"({"kind": "surrogate"})");
  try {
    EvaluationStore broken(dir, true);
    ADD_FAILURE() << "an unknown record kind was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("odd.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown record kind 'surrogate'"), std::string::npos)
        << e.what();
  }
}

constexpr const char* kSimulatedJob = R"(
source = "simulated"
evaluations = 5
seeds_per_evaluation = 1
fresh_seeds = 1
terrains = ["63", "25"]
[subject]
id = "S1"
mass_kg = 59.0
leg_length_m = 0.9
[variables.K_d_nm_per_deg]
lower = 10.0
upper = 20.0
start = 15.0
[weights]
lambda_l_ml = 0.0
lambda_l_ap = 0.0
lambda_l_vt = 0.0
[analysis]
lyapunov_normalisation = "stride"
)";

std::string ErrorOf(const std::string& text) {
  try {
    ParseTuneJob(text, "job.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Under the shared stride rule a short trial loses no strides: 20 for the
// exponents and 1 the recording may end inside make 21; without exponents
// the margins need 5 (+1), below the job's floor of 10.
TEST(WeightedMetrics, TooFewStridesForAWeightedMetricAreRefusedBeforeTheJobRuns) {
  const std::string job = kSimulatedJob;
  const std::string e = ErrorOf(job + "[simulation]\nstrides = 15\n");
  EXPECT_NE(e.find("simulation.strides"), std::string::npos) << e;
  EXPECT_NE(e.find("15 strides"), std::string::npos) << e;
  EXPECT_NE(e.find("at least 21"), std::string::npos) << e;
  EXPECT_EQ(ErrorOf(job + "[simulation]\nstrides = 21\n"), "");
  std::string margins_only = kSimulatedJob;
  margins_only.insert(margins_only.find("[analysis]"),
                      "lambda_s_ml = 0.0\nlambda_s_ap = 0.0\nlambda_s_vt = 0.0\n");
  EXPECT_EQ(ErrorOf(margins_only + "[simulation]\nstrides = 10\n"), "");
}

// The minimum is real: the walker's rollout at the minimum gives every
// weighted metric; at fewer strides its λ are missing, which the cost
// would have read as 0.
TEST(WeightedMetrics, MinimumStridesGiveEveryWeightedMetricAndFewerDoNot) {
  TuneJob job = ParseTuneJob(std::string(kSimulatedJob) + "[simulation]\nstrides = 21\n", "job.toml");
  ASSERT_EQ(MinRolloutStrides(job.weights), 21);
  ControllerSetting tc;
  tc.admittance = false;
  const GaitMetrics enough = MakeSimulatedRollout(job)(tc, "63", 1);
  EXPECT_EQ(MissingWeightedMetrics(enough, job.weights), "");
  job.strides = 15;
  const GaitMetrics short_run = MakeSimulatedRollout(job)(tc, "63", 1);
  EXPECT_NE(MissingWeightedMetrics(short_run, job.weights).find("lambda_s_ml"), std::string::npos);
}

// A rollout that cannot give λ_S,ML for K_d > 18: those evaluations fail;
// they are not cheaper than the rest. A TC baseline without a weighted
// metric stops the job.
TEST(WeightedMetrics, AnEvaluationMissingAWeightedMetricFails) {
  const fs::path dir = TestDir();
  TuneJob job = ParseTuneJob(R"(
source = "simulated"
evaluations = 12
seeds_per_evaluation = 1
fresh_seeds = 1
terrains = ["63"]
[variables.K_d_nm_per_deg]
lower = 5.0
upper = 25.0
start = 15.0
[weights]
regularisation = 0.0
)", dir / "job.toml");
  auto full = [](double k_d) {
    GaitMetrics m;
    m["fell"] = 0.0;
    for (const char* d : {"ml", "ap", "vt"}) {
      // Falls toward high K_d: a cost that would reward a missing λ there.
      m[std::string("lambda_s_") + d] = 1.0 - 0.02 * k_d;
      m[std::string("lambda_l_") + d] = 0.1;
    }
    for (const char* s : {"left", "right"}) {
      m[std::string("mos_ml_") + s + "_mm"] = 50.0;
      m[std::string("mos_ap_") + s + "_mm"] = 30.0;
    }
    return m;
  };
  TuneRunOptions opt;
  opt.out_dir = dir / "out";
  opt.rollout = [&](const ControllerSetting& s, const std::string&, uint64_t) {
    const double k = s.admittance ? s.k_d_nm_per_deg : 15.0;
    GaitMetrics m = full(k);
    if (s.admittance && k > 18.0) m.erase("lambda_s_ml");
    return m;
  };
  const nlohmann::json result = RunTuneJob(job, opt);
  int failed = 0;
  double lowest_failed = 1e300;
  for (const auto& h : result["runs"][0]["history"]) {
    const double k_d = h["K_d_nm_per_deg"].get<double>();
    if (k_d > 18.0) {
      EXPECT_FALSE(h["ok"].get<bool>()) << h.dump();
      EXPECT_TRUE(h["cost"].is_null()) << h.dump();
      EXPECT_NE(h.value("error", std::string()).find("lambda_s_ml"), std::string::npos) << h.dump();
      lowest_failed = std::min(lowest_failed, k_d);
      ++failed;
    } else {
      EXPECT_TRUE(h["ok"].get<bool>()) << h.dump();
    }
  }
  EXPECT_GT(failed, 0) << "the search never went past K_d = 18: the test proves nothing";
  // The answer stays short of the region the metrics could not be computed in.
  EXPECT_LT(result["optimum"]["K_d_nm_per_deg"].get<double>(), lowest_failed);

  TuneRunOptions no_baseline = opt;
  no_baseline.out_dir = dir / "out2";
  no_baseline.rollout = [&](const ControllerSetting& s, const std::string&, uint64_t) {
    GaitMetrics m = full(15.0);
    if (!s.admittance) m.erase("mos_ml_left_mm");
    return m;
  };
  try {
    RunTuneJob(job, no_baseline);
    ADD_FAILURE() << "a TC baseline without a weighted metric was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("mos_ml_left_mm"), std::string::npos) << e.what();
  }
}

// ---- kill -9 at random instants, then --resume ----

int RunAnkletune(const std::vector<std::string>& args) {
  std::string cmd = "'" + kBinary.string() + "'";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

size_t Checkpoints(const fs::path& out) {
  size_t n = 0;
  std::error_code ec;
  if (!fs::exists(out / "evaluations", ec)) return 0;
  for (const auto& e : fs::directory_iterator(out / "evaluations", ec)) {
    n += e.path().extension() == ".json" ? 1 : 0;
  }
  return n;
}

// Starts `tune job --out out -j 2 [--resume]`, waits until `checkpoints`
// records exist (0: none to wait for) and then `delay_ms` more, and kills
// it with SIGKILL. Returns whether it had finished first.
bool StartAndKill(const fs::path& job, const fs::path& out, bool resume, size_t checkpoints,
                  int delay_ms) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    if (null >= 0) {
      dup2(null, 1);
      dup2(null, 2);
    }
    if (resume) {
      execl(kBinary.c_str(), kBinary.c_str(), "tune", job.c_str(), "--out", out.c_str(), "-j",
            "2", "-q", "--resume", static_cast<char*>(nullptr));
    } else {
      execl(kBinary.c_str(), kBinary.c_str(), "tune", job.c_str(), "--out", out.c_str(), "-j",
            "2", "-q", static_cast<char*>(nullptr));
    }
    _exit(127);
  }
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(5);
  while (Checkpoints(out) < checkpoints && std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto kill_at = std::chrono::steady_clock::now() + std::chrono::milliseconds(delay_ms);
  while (std::chrono::steady_clock::now() < kill_at) {
    if (waitpid(pid, &status, WNOHANG) == pid) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return WIFEXITED(status);
}

// Runs the job once through, then twice killed at random instants and
// resumed to the end; result.json must be the same bytes.
void KillResumeIsBitForBit(const fs::path& dir, const fs::path& job, bool writes_checkpoints) {
  const fs::path whole = dir / "whole";
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(RunAnkletune({"tune", job.string(), "--out", whole.string(), "-j", "2", "-q"}), 0);
  const int whole_ms = static_cast<int>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                            std::chrono::steady_clock::now() - t0).count());
  const std::string expected = datasets::ReadFile(whole / "result.json");

  // First kill: after a random number of the run's checkpoints (so inside
  // the search) and a random fraction of a rollout more; second kill (of the
  // resumed run): at a random instant of it.
  // A fixed seed (tests/README.md); ANKLETUNE_KILL_SEED draws other
  // instants. The machine's load moves them further from run to run.
  const char* env = std::getenv("ANKLETUNE_KILL_SEED");
  const unsigned seed = env != nullptr ? static_cast<unsigned>(std::strtoul(env, nullptr, 10)) : 19u;
  std::mt19937 rng(seed);
  const size_t records = writes_checkpoints ? Checkpoints(whole) : 0;
  const size_t after = records > 1 ? std::uniform_int_distribution<size_t>(1, records - 1)(rng) : 0;
  const int step_ms = records > 0 ? whole_ms / static_cast<int>(records) : whole_ms * 3 / 4;
  const int first = std::uniform_int_distribution<int>(0, std::max(1, step_ms))(rng);
  const int second = std::uniform_int_distribution<int>(0, std::max(1, whole_ms * 3 / 4))(rng);
  const fs::path killed = dir / "killed";
  SCOPED_TRACE("kill after " + std::to_string(after) + " of " + std::to_string(records) +
               " checkpoints + " + std::to_string(first) + " ms, then the resumed run at " +
               std::to_string(second) + " ms (seed " + std::to_string(seed) +
               "), uninterrupted run " + std::to_string(whole_ms) + " ms");
  const bool finished = StartAndKill(job, killed, false, after, first);
  if (!finished && after > 0) {
    EXPECT_FALSE(fs::exists(killed / "result.json"));
    EXPECT_NE(RunAnkletune({"tune", job.string(), "--out", killed.string(), "-q"}), 0)
        << "a run into a killed job's directory without --resume must refuse";
  }
  StartAndKill(job, killed, true, 0, second);
  ASSERT_EQ(RunAnkletune({"tune", job.string(), "--out", killed.string(), "-j", "2", "-q", "--resume"}), 0);
  EXPECT_EQ(datasets::ReadFile(killed / "result.json"), expected)
      << "resumed result.json differs from the uninterrupted run's";
}

TEST(KillResume, SimulatedJobOnBothTerrainsResumesBitForBit) {
  if (!fs::exists(kBinary)) GTEST_SKIP() << kBinary << " not built";
  const fs::path dir = TestDir();
  datasets::WriteFileAtomic(dir / "job.toml",
                            std::string(kSimulatedJob) + "[simulation]\nstrides = 21\n");
  KillResumeIsBitForBit(dir, dir / "job.toml", true);
  // Baselines and evaluations of both terrains were checkpointed.
  EXPECT_TRUE(fs::exists(dir / "killed" / "evaluations" / "baseline_tuning_63.json"));
  EXPECT_TRUE(fs::exists(dir / "killed" / "evaluations" / "baseline_tuning_25.json"));
  const auto result = nlohmann::json::parse(datasets::ReadFile(dir / "whole" / "result.json"));
  ASSERT_EQ(result["runs"].size(), 2u);
}

TEST(KillResume, LoggedJobOnBothTerrainsResumesBitForBit) {
  if (!fs::exists(kBinary)) GTEST_SKIP() << kBinary << " not built";
  const fs::path dir = TestDir();
  // Logged trials: the walker with TC and with the AC at two K_d on each
  // terrain, recorded as sessions.
  std::string sessions;
  for (const char* terrain : {"63", "25"}) {
    for (const char* setting : {"tc", "ac10", "ac20"}) {
      const std::string name = std::string(setting) + "_" + terrain;
      std::string config = std::string("[subject]\nmass_kg = 59.0\nleg_length_m = 0.9\n") +
                           "[terrain]\nleft_kn_per_m = " + terrain + ".0\nright_kn_per_m = " +
                           terrain + ".0\n[walking]\nspeed_m_per_s = 0.65\n[controller]\n";
      if (std::string(setting) == "tc") {
        config += "kind = \"tibia\"\n";
      } else {
        config += std::string("kind = \"admittance\"\nk_d_nm_per_deg = ") + (setting + 2) +
                  ".0\nfeedback_gain_k = 0.45\nb_d_nms_per_deg = 0.0\n";
      }
      config += "[trial]\nstrides = 60\nseed = 1\nwarmup_strides = 5\n";
      datasets::WriteFileAtomic(dir / (name + ".toml"), config);
      ASSERT_EQ(RunAnkletune({"simulate", (dir / (name + ".toml")).string(), "--out",
                     (dir / "sessions" / name).string(), "--quiet"}),
                0)
          << name;
      sessions += std::string(sessions.empty() ? "" : ", ") + "\"" +
                  (dir / "sessions" / name).string() + "\"";
    }
  }
  const std::string job = std::string(R"(
source = "logged"
evaluations = 8
fresh_seeds = 1
terrains = ["63", "25"]
[variables.K_d_nm_per_deg]
lower = 8.0
upper = 22.0
start = 15.0
[weights]
lambda_l_ml = 0.0
lambda_l_ap = 0.0
lambda_l_vt = 0.0
[analysis]
lyapunov_normalisation = "stride"
[logged]
sessions = [)") + sessions + "]\n";
  datasets::WriteFileAtomic(dir / "job.toml", job);
  KillResumeIsBitForBit(dir, dir / "job.toml", false);
  const auto result = nlohmann::json::parse(datasets::ReadFile(dir / "whole" / "result.json"));
  ASSERT_EQ(result["runs"].size(), 2u) << "one run per terrain";
}

}  // namespace
}  // namespace ankletune::tuning
