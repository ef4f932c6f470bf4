// `ankletune run JOB.toml --out DIR`: the main job (app/run_job.h). Prints
// one line per stage ("cached" or "ran"), then where the outputs are and
// the summary table. A failed stage exits 1 naming the stage; the stages
// that completed keep their outputs.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "app/command.h"
#include "app/run_job.h"
#include "datasets/atomic_file.h"

namespace ankletune::app {
namespace {

struct RunArgs {
  std::string job;
  std::string out;
  bool force = false;
};

std::filesystem::path SelfExecutable() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot locate the ankletune executable (/proc/self/exe)");
  return p;
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<RunArgs>();
  CLI::App* cmd = root.add_subcommand(
      "run", "Run a job file: fit LUTs, analyse, compare, tune, export, push (cached by input hash)");
  cmd->add_option("job", args->job, "job file (TOML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "output directory (one sub-directory per stage)")->required();
  cmd->add_flag("--force", args->force, "run every stage even when its stamp matches");
  CLI::App* app_root = &root;
  cmd->callback([args, app_root] {
    RunJobOptions o;
    o.job_file = args->job;
    o.out_dir = args->out;
    o.binary = SelfExecutable();
    o.force = args->force;
    try {
      app_root->get_subcommand("report");
    } catch (const CLI::OptionNotFound&) {
      o.report_available = false;
    }
    o.print = [](const std::string& line) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    };
    RunJob(o);
    const std::filesystem::path summary = std::filesystem::path(args->out) / "summary" / "summary.md";
    std::printf("outputs in %s\n", args->out.c_str());
    if (std::filesystem::exists(summary)) {
      std::printf("summary: %s\n\n%s", summary.c_str(), datasets::ReadFile(summary).c_str());
    }
  });
}

static CommandRegistrar reg("run", &Setup);

}  // namespace
}  // namespace ankletune::app
