// `ankletune compare SESSION_DIR... --baseline SESSION_DIR [--baseline ...]
//  --out DIR [--alpha A] [--events forcemat|markers|prosthesis]
//  [--lyapunov-normalisation run|stride]`: the paper's
// controller comparison (gait/compare.h). Each session is read, analysed
// (gait/analysis.h) and its stability measures computed (gait/stability.h);
// each trial is compared with the baseline of the same subject and terrain
// (or the only baseline). Writes DIR/comparison.json, comparison.csv and
// comparison.md through an AtomicDirectory.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"
#include "datasets/input_error.h"
#include "datasets/output_guard.h"
#include "datasets/session_io.h"
#include "gait/analysis.h"
#include "gait/compare.h"
#include "gait/stability.h"

namespace ankletune::app {
namespace {

struct CompareArgs {
  std::vector<std::string> sessions;
  std::vector<std::string> baselines;
  std::string out;
  std::string events;
  double alpha = 0.01;
  std::string lyapunov_normalisation = "run";
  bool quiet = false;
  bool force = false;
};

gait::Trial Load(const std::string& path, const CompareArgs& a,
                 gait::TimeNormalisation normalisation) {
  const std::filesystem::path dir(path);
  if (!std::filesystem::is_directory(dir)) throw datasets::InputError(path + ": not a session directory");
  const datasets::Session session = datasets::ReadSession(dir);
  gait::AnalysisOptions options;
  if (!a.events.empty()) options.events = gait::ParseEventMethod(a.events);
  const gait::SessionAnalysis analysis = gait::RunAnalysis(session, options);
  gait::Trial t;
  t.path = std::filesystem::absolute(dir).lexically_normal().string();
  std::string hashes;
  for (const char* file : {"session.toml", "prosthesis.csv", "markers.csv", "cop.csv", "events.csv"}) {
    if (std::filesystem::exists(dir / file)) hashes += datasets::HashFileFnv1a64(dir / file);
  }
  t.input_hash = datasets::Fnv1a64Hex(hashes);
  t.subject = session.meta.subject.id;
  t.terrain = gait::TerrainLabel(session.meta.terrain);
  t.controller = gait::ControllerLabel(session.meta.controller);
  gait::StabilityOptions stability;
  stability.time_normalisation = normalisation;
  t.stability = gait::ComputeStability(analysis, stability);
  if (!a.quiet) {
    std::fprintf(stderr, "ankletune compare: %s: %s, %s, %s\n", path.c_str(), t.subject.c_str(),
                 t.terrain.c_str(), t.controller.c_str());
  }
  return t;
}

void Run(const CompareArgs& a) {
  datasets::OutputGuard guard(a.force);
  for (const auto& s : a.sessions) guard.Input(s, "session");
  for (const auto& b : a.baselines) guard.Input(b, "--baseline");
  guard.OutputDirectory("--out", a.out).Check();
  const gait::TimeNormalisation normalisation =
      gait::ParseTimeNormalisation(a.lyapunov_normalisation, "--lyapunov-normalisation");
  std::vector<gait::Trial> baselines, trials;
  for (const auto& b : a.baselines) baselines.push_back(Load(b, a, normalisation));
  for (const auto& s : a.sessions) trials.push_back(Load(s, a, normalisation));
  gait::CompareOptions options;
  options.alpha = a.alpha;
  const nlohmann::json comparison = gait::CompareTrials(trials, baselines, options);
  datasets::AtomicDirectory out(a.out);
  datasets::WriteFileAtomic(out.staging() / "comparison.json", comparison.dump(2) + "\n");
  datasets::WriteFileAtomic(out.staging() / "comparison.csv", gait::CompareCsv(comparison));
  const std::string md = gait::CompareMarkdown(comparison);
  datasets::WriteFileAtomic(out.staging() / "comparison.md", md);
  out.Commit();
  if (!a.quiet) std::printf("%s", md.c_str());
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<CompareArgs>();
  CLI::App* cmd = root.add_subcommand(
      "compare", "Compare controllers: Lyapunov exponents and margins of stability against a baseline");
  cmd->add_option("sessions", args->sessions, "session directories to compare")->required();
  cmd->add_option("--baseline", args->baselines,
                  "baseline session (tibia controller); repeat per subject and terrain")
      ->required();
  cmd->add_option("--out", args->out, "output directory (replaced atomically; refused if it holds files no ankletune command wrote, unless --force)")->required();
  cmd->add_option("--alpha", args->alpha, "significance level of the rank-sum tests")
      ->capture_default_str()
      ->check(CLI::Range(1e-9, 0.5));
  cmd->add_option("--events", args->events, "event source (default: automatic)")
      ->check(CLI::IsMember({"forcemat", "markers", "prosthesis"}));
  cmd->add_option("--lyapunov-normalisation", args->lyapunov_normalisation,
                  "time normalisation before the Lyapunov exponents: run (the paper's) or stride")
      ->capture_default_str();
  cmd->add_flag("-q,--quiet", args->quiet, "print nothing on success");
  cmd->add_flag("--force", args->force, "replace an existing output directory even if it holds files no ankletune command wrote");
  cmd->callback([args] { Run(*args); });
}

const CommandRegistrar reg("compare", &Setup);

}  // namespace
}  // namespace ankletune::app
