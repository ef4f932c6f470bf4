// `ankletune tune JOB.toml --out DIR [-j N] [--resume]`: search K_d, K and
// B_d against the stability cost (tuning/tune_job.h) and write
// DIR/result.json, DIR/evaluations/ (checkpoints) and DIR/params.json.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "app/tune_params.h"
#include "datasets/input_error.h"
#include "datasets/output_guard.h"
#include "tuning/sim_rollout.h"
#include "tuning/tune_job.h"

namespace ankletune::app {
namespace {

struct TuneArgs {
  std::string job;
  std::string out;
  int threads = 1;
  bool resume = false;
  bool quiet = false;
};

std::string FormatEta(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  char buf[32];
  const int s = static_cast<int>(seconds);
  std::snprintf(buf, sizeof buf, "%dm%02ds", s / 60, s % 60);
  return buf;
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<TuneArgs>();
  CLI::App* cmd = root.add_subcommand(
      "tune", "Optimise the admittance parameters (K_d, K, B_d) against a stability cost");
  cmd->add_option("job", args->job, "job file (TOML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output directory (checkpoints, result.json, params.json)")
      ->required();
  cmd->add_option("-j,--jobs", args->threads, "evaluations run in parallel")
      ->check(CLI::Range(1, 256))
      ->capture_default_str();
  cmd->add_flag("--resume", args->resume,
                "continue a killed job from DIR/evaluations without repeating finished work");
  cmd->add_flag("-q,--quiet", args->quiet, "no progress line");
  cmd->callback([args] {
    const tuning::TuneJob job = tuning::ReadTuneJob(args->job);
    datasets::OutputGuard guard;
    guard.Input(args->job, "job");
    for (const auto& s : job.logged_sessions) guard.Input(s, "session");
    guard.OutputDirectoryKeepingFiles("--out", args->out).Check();
    tuning::TuneRunOptions options;
    options.out_dir = args->out;
    options.threads = args->threads;
    options.resume = args->resume;
    if (job.source == tuning::GaitSourceKind::kSimulated) {
      options.rollout = tuning::MakeSimulatedRollout(job);
    }
    if (!args->quiet) {
      options.progress = [](const tuning::TuneProgress& p) {
        const auto& s = p.search;
        const double eta = s.evaluations_done > 0
                               ? s.elapsed_s / s.evaluations_done *
                                     (s.evaluations_total - s.evaluations_done)
                               : -1.0;
        std::string x;
        for (double v : s.current_x) {
          char buf[32];
          std::snprintf(buf, sizeof buf, "%s%.4g", x.empty() ? "" : ", ", v);
          x += buf;
        }
        std::fprintf(stderr, "\r[%s] evaluations %d/%d  best cost %.4g  at (%s)  ETA %s   ",
                     p.terrain.c_str(), s.evaluations_done, s.evaluations_total, s.best_cost,
                     x.c_str(), FormatEta(eta).c_str());
        std::fflush(stderr);
      };
    }
    const nlohmann::json result = tuning::RunTuneJob(job, options);
    if (!args->quiet) std::fputc('\n', stderr);
    WriteTunedParameters(job, result, args->out);
    for (const auto& run : result["runs"]) {
      std::printf("terrain %s: optimum", run["terrains"].dump().c_str());
      for (const auto& [k, v] : run["optimum"].items()) {
        std::printf(" %s=%.4g", k.c_str(), v.get<double>());
      }
      std::printf("  (Ipopt: %s; %s)\n", run.value("ipopt_status", std::string("-")).c_str(),
                  run.value("stop_reason", std::string("surrogate of logged trials")).c_str());
      if (run.contains("cost")) {
        std::printf("  cost:");
        for (const auto& [k, v] : run["cost"].items()) std::printf(" %s=%.4g", k.c_str(), v.get<double>());
        std::printf("\n");
      }
    }
    std::printf("results in %s/result.json\n", args->out.c_str());
  });
}

static CommandRegistrar reg("tune", &Setup);

}  // namespace
}  // namespace ankletune::app
