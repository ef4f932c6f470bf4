// `ankletune validate SESSION_DIR|SWEEP.csv`: check a recording and print
// what is in it (datasets/validate.h). Writes nothing; exit 1 on any error.
#include <cstdio>
#include <memory>
#include <string>

#include "app/command.h"
#include "datasets/validate.h"

namespace ankletune::app {
namespace {

struct ValidateArgs {
  std::string path;
  size_t max_gap_frames = datasets::SessionReadOptions{}.max_gap_frames;
};

void Setup(CLI::App& root) {
  auto args = std::make_shared<ValidateArgs>();
  CLI::App* cmd = root.add_subcommand(
      "validate", "Check a session directory or calibration sweep CSV and summarise it");
  cmd->add_option("path", args->path, "session directory (or its session.toml) or sweep .csv")
      ->required();
  cmd->add_option("--max-gap-frames", args->max_gap_frames,
                  "longest marker gap filled by cubic interpolation (0: none)")
      ->capture_default_str();
  cmd->callback([args] {
    datasets::ValidateOptions options;
    options.session.max_gap_frames = args->max_gap_frames;
    const std::string summary = datasets::ValidatePath(args->path, options);
    std::fputs(summary.c_str(), stdout);
  });
}

static CommandRegistrar reg("validate", &Setup);

}  // namespace
}  // namespace ankletune::app
