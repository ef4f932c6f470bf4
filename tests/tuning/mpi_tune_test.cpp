// `ankletune tune` run as a program: under mpirun with 2, 3 and 5 ranks, on
// threads, killed and resumed — the result must not depend on how it ran.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <thread>

#include "datasets/atomic_file.h"

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kBin = fs::path(ANKLETUNE_BINARY_DIR) / "app" / "ankletune";

std::string Mpirun(int ranks) {
#ifdef ANKLETUNE_MPIEXEC
  return std::string(ANKLETUNE_MPIEXEC) + " --allow-run-as-root --oversubscribe -n " +
         std::to_string(ranks) + " ";
#else
  (void)ranks;
  return "";
#endif
}

#ifdef ANKLETUNE_MPIEXEC
#define REQUIRE_MPI()
#else
#define REQUIRE_MPI() GTEST_SKIP() << "built without MPI"
#endif

fs::path Fresh(const std::string& name) {
  // The pid keeps two checkouts' test runs on one machine apart.
  const fs::path dir =
      fs::temp_directory_path() / ("ankletune_mpi_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Exit status of a shell command (its stderr into `log`).
int Shell(const std::string& cmd, const fs::path& log) {
  const int status = std::system((cmd + " > " + log.string() + " 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string Tune(const fs::path& job, const fs::path& out, const std::string& extra = "") {
  return kBin.string() + " tune " + job.string() + " --out " + out.string() + " " + extra;
}

std::string Slurp(const fs::path& p) { return ankletune::datasets::ReadFile(p); }

// result.json without the one field that says how a run got there (how
// many evaluations it took from a killed run's checkpoints).
json Comparable(const fs::path& result) {
  json j = json::parse(Slurp(result));
  for (auto& run : j["runs"]) run.erase("reused_evaluations");
  return j;
}

size_t Records(const fs::path& evaluations) {
  size_t n = 0;
  if (!fs::exists(evaluations)) return 0;
  for (const auto& e : fs::directory_iterator(evaluations)) {
    const std::string name = e.path().filename().string();
    n += e.path().extension() == ".json" && name.rfind("baseline_", 0) != 0;
  }
  return n;
}

pid_t Spawn(const std::string& cmd, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string c = "exec " + cmd + " > " + log.string() + " 2>&1";
    execl("/bin/sh", "sh", "-c", c.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

int Wait(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

bool WaitForRecords(const fs::path& evaluations, size_t n) {
  for (int i = 0; i < 6000; ++i) {
    if (Records(evaluations) >= n) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return false;
}

// The pid of MPI rank `rank` among mpirun's children.
pid_t RankPid(pid_t mpirun, int rank) {
  const std::string want = "OMPI_COMM_WORLD_RANK=" + std::to_string(rank);
  for (const auto& task : fs::directory_iterator("/proc/" + std::to_string(mpirun) + "/task")) {
    std::ifstream children(task.path() / "children");
    pid_t child;
    while (children >> child) {
      std::ifstream env("/proc/" + std::to_string(child) + "/environ");
      std::string entry;
      while (std::getline(env, entry, '\0')) {
        if (entry == want) return child;
      }
    }
  }
  return -1;
}

const char* kSynthetic = R"(source = "synthetic"
evaluations = 20
seeds_per_evaluation = 3
fresh_seeds = 6
[variables.K_d_nm_per_deg]
lower = 5.0
upper = 25.0
start = 10.0
[variables.K]
lower = 0.2
upper = 0.8
start = 0.45
[synthetic]
optimum = [18.0, 0.6]
noise_sd = 0.05
evaluation_delay_s = 0.004
)";

TEST(MpiTuneTest, SyntheticJobGivesTheSameResultOnThreadsAndAnyNumberOfRanks) {
  REQUIRE_MPI();
  const fs::path dir = Fresh("synthetic");
  ankletune::datasets::WriteFileAtomic(dir / "job.toml", kSynthetic);
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "j1", "-j 1"), dir / "j1.log"), 0) << Slurp(dir / "j1.log");
  const std::string reference = Slurp(dir / "j1" / "result.json");
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "j2", "-j 2"), dir / "j2.log"), 0);
  EXPECT_EQ(Slurp(dir / "j2" / "result.json"), reference);
  for (int ranks : {2, 3, 5}) {
    const std::string name = "n" + std::to_string(ranks);
    ASSERT_EQ(Shell(Mpirun(ranks) + Tune(dir / "job.toml", dir / name), dir / (name + ".log")), 0)
        << Slurp(dir / (name + ".log"));
    EXPECT_EQ(Slurp(dir / name / "result.json"), reference) << ranks << " ranks";
    const std::string log = Slurp(dir / (name + ".log"));
    // Rank 0 alone reports: one progress line per finished evaluation.
    const std::regex line(R"(\[synthetic\] \d+m\d\ds  evaluations (\d+)/20  best cost .* ETA )");
    int lines = 0;
    for (std::sregex_iterator it(log.begin(), log.end(), line), end; it != end; ++it) ++lines;
    EXPECT_EQ(lines, 20) << log;
    EXPECT_NE(log.find(std::to_string(ranks - 1) + " MPI worker rank"), std::string::npos) << log;
  }
  const json progress = json::parse(Slurp(dir / "n5" / "progress.json"));
  EXPECT_EQ(progress["evaluations_done"], 20);
  EXPECT_EQ(progress["evaluations_budget"], 20);
  EXPECT_EQ(progress["workers"], 4);

  // Several candidates per iteration: what -j 1 computes for the key is
  // what 5 ranks compute, and the key is recorded.
  ankletune::datasets::WriteFileAtomic(dir / "wide.toml",
                                       std::string(kSynthetic) + "[search]\nparallel_candidates = 4\n");
  ASSERT_EQ(Shell(Tune(dir / "wide.toml", dir / "w1", "-j 1"), dir / "w1.log"), 0);
  ASSERT_EQ(Shell(Mpirun(5) + Tune(dir / "wide.toml", dir / "w5"), dir / "w5.log"), 0);
  EXPECT_EQ(Slurp(dir / "w5" / "result.json"), Slurp(dir / "w1" / "result.json"));
  const json wide = json::parse(Slurp(dir / "w1" / "result.json"));
  EXPECT_EQ(wide["search"]["parallel_candidates"], 4);
  EXPECT_NE(wide["runs"][0]["history"], json::parse(reference)["runs"][0]["history"]);
}

// Two terrains, eight candidates per iteration: the terrains' runs share
// the pool (their progress lines interleave), and what -j 1 computes is what
// -j 2 and 3 ranks compute.
TEST(MpiTuneTest, TwoTerrainsRunTogetherAndEightCandidatesGiveTheSameResult) {
  REQUIRE_MPI();
  const fs::path dir = Fresh("two_terrains");
  std::string job = std::regex_replace(std::string(kSynthetic), std::regex("evaluations = 20"),
                                       "evaluations = 24\nterrains = [\"63\", \"25\"]");
  job += "[search]\nparallel_candidates = 8\n";
  ankletune::datasets::WriteFileAtomic(dir / "job.toml", job);
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "j1", "-j 1"), dir / "j1.log"), 0) << Slurp(dir / "j1.log");
  const std::string reference = Slurp(dir / "j1" / "result.json");
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "j2", "-j 2"), dir / "j2.log"), 0);
  EXPECT_EQ(Slurp(dir / "j2" / "result.json"), reference);
  ASSERT_EQ(Shell(Mpirun(3) + Tune(dir / "job.toml", dir / "n3"), dir / "n3.log"), 0)
      << Slurp(dir / "n3.log");
  EXPECT_EQ(Slurp(dir / "n3" / "result.json"), reference);
  const json r = json::parse(reference);
  ASSERT_EQ(r["runs"].size(), 2u);
  EXPECT_EQ(r["runs"][0]["terrains"][0], "63");
  EXPECT_EQ(r["runs"][1]["terrains"][0], "25");
  EXPECT_NE(r["runs"][0]["history"], r["runs"][1]["history"]);   // each its own noise
  for (const auto& run : r["runs"]) EXPECT_EQ(run["history"].size(), 24u);
  // One after the other, every [63] line would come before the first [25].
  for (const char* log : {"j1.log", "n3.log"}) {
    const std::string text = Slurp(dir / log);
    const size_t first_25 = text.find("[25] "), last_63 = text.rfind("[63] ");
    ASSERT_NE(first_25, std::string::npos) << text;
    ASSERT_NE(last_63, std::string::npos) << text;
    EXPECT_LT(first_25, last_63) << log << ":\n" << text;
  }
}

TEST(MpiTuneTest, KilledWorkerRankEndsTheRunCleanlyAndResumeGivesTheSameResult) {
  REQUIRE_MPI();
  const fs::path dir = Fresh("kill");
  // 60 evaluations × 3 rollouts of 20 ms on 2 workers: about 2 s of work.
  std::string job = std::regex_replace(std::string(kSynthetic), std::regex("evaluations = 20"),
                                       "evaluations = 60");
  job = std::regex_replace(job, std::regex("evaluation_delay_s = 0.004"), "evaluation_delay_s = 0.02");
  ankletune::datasets::WriteFileAtomic(dir / "job.toml", job);
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "whole", "-j 1 -q"), dir / "whole.log"), 0);

  const pid_t mpirun = Spawn(Mpirun(3) + Tune(dir / "job.toml", dir / "killed"), dir / "killed.log");
  ASSERT_TRUE(WaitForRecords(dir / "killed" / "evaluations", 10)) << Slurp(dir / "killed.log");
  const pid_t worker = RankPid(mpirun, 1);
  ASSERT_GT(worker, 0);
  ASSERT_EQ(kill(worker, SIGKILL), 0);
  const int rc = Wait(mpirun);
  const std::string log = Slurp(dir / "killed.log");
  EXPECT_NE(rc, 0) << log;
  EXPECT_FALSE(fs::exists(dir / "killed" / "result.json")) << "the run went on without a worker";
  // mpirun names the rank that died; rank 0 says the checkpoints are whole.
  EXPECT_NE(log.find("signal 9"), std::string::npos) << log;
  // Every record left is whole.
  for (const auto& e : fs::directory_iterator(dir / "killed" / "evaluations")) {
    if (e.path().extension() != ".json") continue;
    EXPECT_NO_THROW(json::parse(Slurp(e.path()))) << e.path();
  }
  ASSERT_EQ(Shell(Mpirun(3) + Tune(dir / "job.toml", dir / "killed", "--resume"), dir / "resumed.log"), 0)
      << Slurp(dir / "resumed.log");
  EXPECT_EQ(Comparable(dir / "killed" / "result.json"), Comparable(dir / "whole" / "result.json"));
  EXPECT_GE(json::parse(Slurp(dir / "killed" / "resume.json"))["runs"][0]["reused_evaluations"].get<int>(), 10);
}

TEST(MpiTuneTest, SigtermStopsWithTheResumableExitCode) {
  const fs::path dir = Fresh("sigterm");
  std::string job = std::regex_replace(std::string(kSynthetic), std::regex("evaluation_delay_s = 0.004"),
                                       "evaluation_delay_s = 0.02");
  ankletune::datasets::WriteFileAtomic(dir / "job.toml", job);
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "whole", "-j 1 -q"), dir / "whole.log"), 0);
  const pid_t pid = Spawn(Tune(dir / "job.toml", dir / "stopped", "-j 2"), dir / "stopped.log");
  ASSERT_TRUE(WaitForRecords(dir / "stopped" / "evaluations", 4));
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  EXPECT_EQ(Wait(pid), 75) << Slurp(dir / "stopped.log");
  EXPECT_NE(Slurp(dir / "stopped.log").find("--resume"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "stopped" / "result.json"));
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "stopped", "-j 2 --resume"), dir / "resumed.log"), 0);
  EXPECT_EQ(Comparable(dir / "stopped" / "result.json"), Comparable(dir / "whole" / "result.json"));
}

TEST(MpiTuneTest, NoiseAdaptiveSeedsAreAddedUntilTheDifferenceIsResolved) {
  REQUIRE_MPI();
  const fs::path dir = Fresh("adaptive");
  ankletune::datasets::WriteFileAtomic(
      dir / "job.toml",
      std::string(kSynthetic) + "[search]\nadaptive_seeds_max = 9\nadaptive_difference_se = 0.02\n");
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "j1", "-j 1"), dir / "j1.log"), 0) << Slurp(dir / "j1.log");
  ASSERT_EQ(Shell(Mpirun(4) + Tune(dir / "job.toml", dir / "n4"), dir / "n4.log"), 0);
  EXPECT_EQ(Slurp(dir / "n4" / "result.json"), Slurp(dir / "j1" / "result.json"));
  const json r = json::parse(Slurp(dir / "j1" / "result.json"));
  EXPECT_EQ(r["adaptive_seeds"]["max"], 9);
  EXPECT_EQ(r["adaptive_seeds"]["difference_se"], 0.02);
  int more = 0, paired = 0;
  for (const auto& h : r["runs"][0]["history"]) {
    const int n = h["metrics"]["seeds_used"].get<int>();
    EXPECT_TRUE(n == 3 || n == 6 || n == 9) << n;
    more += n > 3;
    if (!h["metrics"].contains("difference_se")) continue;   // an incumbent
    ++paired;
    const double se = h["metrics"]["difference_se"].get<double>();
    // Final: the difference resolved, or out of seeds.
    EXPECT_TRUE(se <= 0.02 || n == 9) << "se " << se << " with " << n << " seeds";
  }
  EXPECT_GT(paired, 15);
  // Independent noise_sd 0.05: the difference of two 3-seed means has
  // SE ≈ 0.05·√2/√3 ≈ 0.041, so most evaluations need more.
  EXPECT_GT(more, 5);
}

// Adaptive seeds on two terrains, stopped and resumed: the incumbent's
// top-ups are recomputed, never recorded, and give the same decisions.
TEST(MpiTuneTest, AdaptiveTwoTerrainJobStoppedAndResumedGivesTheSameResult) {
  const fs::path dir = Fresh("adaptive_resume");
  std::string job = std::regex_replace(std::string(kSynthetic), std::regex("evaluation_delay_s = 0.004"),
                                       "evaluation_delay_s = 0.02");
  job = std::regex_replace(job, std::regex("fresh_seeds = 6"), "fresh_seeds = 6\nterrains = [\"63\", \"25\"]");
  job += "[search]\nadaptive_seeds_max = 9\nadaptive_difference_se = 0.02\nparallel_candidates = 4\n";
  ankletune::datasets::WriteFileAtomic(dir / "job.toml", job);
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "whole", "-j 1 -q"), dir / "whole.log"), 0)
      << Slurp(dir / "whole.log");
  const pid_t pid = Spawn(Tune(dir / "job.toml", dir / "stopped", "-j 2"), dir / "stopped.log");
  ASSERT_TRUE(WaitForRecords(dir / "stopped" / "evaluations", 6));
  ASSERT_EQ(kill(pid, SIGTERM), 0);
  EXPECT_EQ(Wait(pid), 75) << Slurp(dir / "stopped.log");
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "stopped", "-j 2 --resume"), dir / "resumed.log"), 0);
  EXPECT_EQ(Slurp(dir / "stopped" / "result.json"), Slurp(dir / "whole" / "result.json"));
  const json resume = json::parse(Slurp(dir / "stopped" / "resume.json"));
  EXPECT_GT(resume["runs"][0]["reused_evaluations"].get<int>() +
                resume["runs"][1]["reused_evaluations"].get<int>(), 5);
}

// A small job on the simulated walker: 32-stride rollouts (the analysis drops
// the first 25 strides and needs 5), the margins of
// stability as the cost (too few strides for the Lyapunov exponents).
const char* kSimulated = R"(source = "simulated"
evaluations = 2
seeds_per_evaluation = 1
fresh_seeds = 2
terrains = ["63"]
[simulation]
strides = 32
[variables.K_d_nm_per_deg]
lower = 10.0
upper = 25.0
start = 15.0
[weights]
lambda_s_ml = 0.0
lambda_s_ap = 0.0
lambda_s_vt = 0.0
lambda_l_ml = 0.0
lambda_l_ap = 0.0
lambda_l_vt = 0.0
)";

TEST(MpiTuneTest, SimulatedJobGivesTheSameResultOnOneThreadAndOn3And5Ranks) {
  REQUIRE_MPI();
  const fs::path dir = Fresh("simulated");
  ankletune::datasets::WriteFileAtomic(dir / "job.toml", kSimulated);
  ASSERT_EQ(Shell(Tune(dir / "job.toml", dir / "j1", "-j 1"), dir / "j1.log"), 0) << Slurp(dir / "j1.log");
  const std::string reference = Slurp(dir / "j1" / "result.json");
  for (int ranks : {3, 5}) {
    const std::string name = "n" + std::to_string(ranks);
    ASSERT_EQ(Shell(Mpirun(ranks) + Tune(dir / "job.toml", dir / name), dir / (name + ".log")), 0)
        << Slurp(dir / (name + ".log"));
    EXPECT_EQ(Slurp(dir / name / "result.json"), reference) << ranks << " ranks";
  }
  // The fresh-seed statistics, recomputed here from the per-seed costs.
  const json st = json::parse(reference)["runs"][0]["fresh_seed_statistics"]["63"];
  const auto tuned = st["cost"]["tuned"]["per_seed"].get<std::vector<double>>();
  for (const char* ref : {"tc", "ac10", "ac15", "ac20"}) {
    const auto other = st["cost"][ref]["per_seed"].get<std::vector<double>>();
    ASSERT_EQ(other.size(), 2u);
    const double d0 = tuned[0] - other[0], d1 = tuned[1] - other[1];
    const double mean = 0.5 * (d0 + d1);
    // n = 2: s_d = |d0 − d1|/√2, SE = s_d/√2 = |d0 − d1|/2.
    EXPECT_NEAR(st["tuned_minus"][ref]["mean"].get<double>(), mean, 1e-12) << ref;
    EXPECT_NEAR(st["tuned_minus"][ref]["se"].get<double>(), std::fabs(d0 - d1) / 2, 1e-12) << ref;
  }
  // The TC is re-measured on the fresh seeds against the tuning seeds'
  // baseline: its two seeds differ (walker noise), not 0 by construction.
  const auto tc = st["cost"]["tc"]["per_seed"].get<std::vector<double>>();
  EXPECT_NE(tc[0], tc[1]);
  EXPECT_EQ(st["summary"].size(), 4u);
}

}  // namespace
