// `ankletune tune JOB.toml --out DIR [-j N] [--resume] [--emit-slurm]`:
// search K_d, K and B_d against the stability cost (tuning/tune_job.h) and
// write DIR/result.json, DIR/evaluations/ (checkpoints), DIR/progress.json
// and DIR/params.json.
//
// Under `mpirun -n N` (or `srun --mpi=pmix`) rank 0 runs the search and
// writes every file; ranks 1..N-1 run rollouts (tuning/mpi_pool.h).
// Exit codes: 0 done; 1 error; 75 stopped by SIGTERM/SIGINT with every
// finished evaluation checkpointed — run again with --resume.
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "app/tune_params.h"
#include "app/tune_slurm.h"
#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "datasets/output_guard.h"
#include "tuning/mpi_pool.h"
#include "tuning/rollout_pool.h"
#include "tuning/sim_rollout.h"
#include "tuning/stop_request.h"
#include "tuning/tune_job.h"

namespace ankletune::app {
namespace {
namespace fs = std::filesystem;

struct TuneArgs {
  std::string job;
  std::string out;
  int threads = 1;
  bool resume = false;
  bool quiet = false;
  bool emit_slurm = false;
  SlurmScriptOptions slurm;
};

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  char buf[32];
  const int s = static_cast<int>(seconds);
  if (s >= 3600) {
    std::snprintf(buf, sizeof buf, "%dh%02dm", s / 3600, s / 60 % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%dm%02ds", s / 60, s % 60);
  }
  return buf;
}

extern "C" void OnStopSignal(int) { tuning::RequestStop(); }

void PrintProgress(const tuning::TuneProgress& p) {
  const auto& s = p.search;
  std::string x;
  for (double v : s.current_x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.4g", x.empty() ? "" : ", ", v);
    x += buf;
  }
  std::fprintf(stderr, "[%s] %s  evaluations %d/%d  best cost %.4g at (%s)  ETA %s\n",
               p.terrain.c_str(), FormatDuration(s.elapsed_s).c_str(), s.evaluations_done,
               s.evaluations_total, s.best_cost, x.c_str(), FormatDuration(p.eta_s).c_str());
  std::fflush(stderr);
}

void PrintSummary(const nlohmann::json& result, const std::string& out) {
  for (const auto& run : result["runs"]) {
    std::printf("terrain %s: optimum", run["terrains"].dump().c_str());
    for (const auto& [k, v] : run["optimum"].items()) std::printf(" %s=%.4g", k.c_str(), v.get<double>());
    std::printf("  (Ipopt: %s; %s)\n", run.value("ipopt_status", std::string("-")).c_str(),
                run.value("stop_reason", std::string("surrogate of logged trials")).c_str());
    if (run.contains("cost")) {
      std::printf("  cost:");
      for (const auto& [k, v] : run["cost"].items()) std::printf(" %s=%.4g", k.c_str(), v.get<double>());
      std::printf("\n");
    }
    if (run.contains("fresh_seed_statistics")) {
      for (const auto& [terrain, st] : run["fresh_seed_statistics"].items()) {
        const auto& tuned = st["cost"]["tuned"];
        std::printf("  %s, fresh seeds: tuned %.3f ± %.3f", terrain.c_str(),
                    tuned["mean"].get<double>(),
                    tuned["se"].is_number() ? tuned["se"].get<double>() : std::nan(""));
        for (const auto& line : st["summary"]) std::printf("; %s", line.get<std::string>().c_str());
        std::printf("\n");
      }
    }
  }
  // The rule every source's sessions are cut by (gait/stride_rule.h), as analyze and compare state it.
  if (result.contains("stride_rule") && result["stride_rule"].contains("text"))
    std::printf("strides: %s\n", result["stride_rule"]["text"].get<std::string>().c_str());
  std::printf("results in %s/result.json\n", out.c_str());
}

void EmitSlurm(const TuneArgs& args) {
  SlurmScriptOptions o = args.slurm;
  o.ankletune = fs::canonical("/proc/self/exe");
  o.job = fs::absolute(args.job);
  o.out_dir = fs::absolute(args.out);
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) throw datasets::InputError(o.out_dir.string() + ": cannot create: " + ec.message());
  const fs::path script = o.out_dir / "tune.sbatch";
  datasets::WriteFileAtomic(script, SlurmScript(o));
  fs::permissions(script, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add);
  std::printf("%s\nsubmit with: sbatch %s\n", script.c_str(), script.c_str());
}

void Run(const TuneArgs& args) {
  tuning::MpiSession mpi(tuning::LaunchedByMpiLauncher());
  if (mpi.active() && mpi.rank() > 0) {
    // A worker finishes its rollout and leaves when rank 0 says so (rank 0
    // stops on the same signal); if rank 0 is gone, the launcher ends it.
    std::signal(SIGTERM, SIG_IGN);
    std::signal(SIGINT, SIG_IGN);
    // Rank 0 reads the same job and reports its errors; a worker only serves.
    tuning::TuneJob job;
    try {
      job = tuning::ReadTuneJob(args.job);
    } catch (const std::exception&) {
      tuning::ServeRollouts([](const tuning::ControllerSetting&, const std::string&,
                               uint64_t) -> tuning::GaitMetrics {
        throw std::runtime_error("worker could not read the job file");
      });
      return;
    }
    tuning::RolloutFunction simulated;
    if (job.source == tuning::GaitSourceKind::kSimulated) simulated = tuning::MakeSimulatedRollout(job);
    tuning::ServeRollouts(tuning::JobRollout(job, simulated));
    return;
  }
  std::signal(SIGTERM, OnStopSignal);
  std::signal(SIGINT, OnStopSignal);
  const tuning::TuneJob job = tuning::ReadTuneJob(args.job);
  datasets::OutputGuard guard;
  guard.Input(args.job, "job");
  for (const auto& s : job.logged_sessions) guard.Input(s, "session");
  guard.OutputDirectoryKeepingFiles("--out", args.out).Check();
  tuning::TuneRunOptions options;
  options.out_dir = args.out;
  options.threads = args.threads;
  options.resume = args.resume;
  if (job.source == tuning::GaitSourceKind::kSimulated) {
    options.rollout = tuning::MakeSimulatedRollout(job);
  }
  std::unique_ptr<tuning::RolloutPool> pool;
  if (mpi.active() && mpi.size() > 1) {
    pool = tuning::MakeMpiPool();
    options.pool = pool.get();
  }
  if (!args.quiet) {
    std::fprintf(stderr, "ankletune tune: rollouts on %s\n",
                 pool ? pool->Describe().c_str()
                      : (std::to_string(args.threads) + (args.threads == 1 ? " thread" : " threads")).c_str());
    options.progress = PrintProgress;
  }
  nlohmann::json result;
  try {
    result = tuning::RunTuneJob(job, options);
  } catch (const tuning::StopRequestedError&) {
    std::fprintf(stderr,
                 "ankletune tune: stopped by a signal; every finished evaluation is in %s/evaluations. "
                 "Continue with: ankletune tune %s --out %s --resume (exit %d: resumable)\n",
                 args.out.c_str(), args.job.c_str(), args.out.c_str(), tuning::kExitResumable);
    std::fflush(stderr);
    mpi.StopWorkers();
    ExitCode() = tuning::kExitResumable;
    return;
  }
  mpi.StopWorkers();
  WriteTunedParameters(job, result, args.out);
  PrintSummary(result, args.out);
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = root.add_subcommand(
      "tune", "Optimise the admittance parameters (K_d, K, B_d) against a stability cost "
              "(threads, or MPI ranks under mpirun/srun)");
  cmd->add_option("job", args->job, "job file (TOML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output directory (checkpoints, result.json, params.json)")
      ->required();
  cmd->add_option("-j,--jobs", args->threads, "rollouts run in parallel (threads; ignored under MPI)")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("--resume", args->resume,
                "continue a killed job from DIR/evaluations without repeating finished work");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress lines");
  cmd->add_flag("--emit-slurm", args->emit_slurm,
                "write DIR/tune.sbatch (MPI under Slurm, requeue-safe) instead of running");
  cmd->add_option("--slurm-ntasks", args->slurm.ntasks, "MPI ranks of the sbatch script (1 search + workers)")
      ->check(CLI::Range(2, 100000))
      ->capture_default_str();
  cmd->add_option("--slurm-time", args->slurm.time_limit, "time limit of the sbatch script")
      ->capture_default_str();
  cmd->add_option("--slurm-launcher", args->slurm.launcher, "srun (--mpi=pmix) or mpirun")
      ->check(CLI::IsMember({"srun", "mpirun"}))
      ->capture_default_str();
  cmd->add_option("--slurm-partition", args->slurm.partition, "partition of the sbatch script");
  cmd->callback([args] {
    if (args->emit_slurm) {
      tuning::ReadTuneJob(args->job);   // refuse a bad job before it queues
      EmitSlurm(*args);
      return;
    }
    Run(*args);
  });
}

static CommandRegistrar reg("tune", &Setup);

}  // namespace
}  // namespace ankletune::app
