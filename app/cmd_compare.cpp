// `ankletune compare SESSION_DIR... --baseline SESSION_DIR [--baseline ...]
//  --out DIR [--alpha A] [--events forcemat|markers|prosthesis]
//  [--lyapunov-normalisation run|stride] [--drop-first auto|N] [--keep N]
//  [--embedding per-trial|per-subject]`: the paper's
// controller comparison (gait/compare.h). Each session is read, analysed
// (gait/analysis.h) and its stability measures computed (gait/stability.h);
// each trial is compared with the baseline of the same subject and terrain
// (or the only baseline). Writes DIR/comparison.json, comparison.csv and
// comparison.md through an AtomicDirectory.
#include <cstdio>
#include <filesystem>
#include <map>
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
  std::string drop_first = "auto";
  size_t keep = gait::kRuleKeep;
  std::string embedding = "per-trial";
  bool quiet = false;
  bool force = false;
};

struct Loaded {
  std::string path, hash;
  datasets::Session session;
};

Loaded Read(const std::string& path) {
  const std::filesystem::path dir(path);
  if (!std::filesystem::is_directory(dir)) throw datasets::InputError(path + ": not a session directory");
  Loaded l;
  l.session = datasets::ReadSession(dir);
  l.path = std::filesystem::absolute(dir).lexically_normal().string();
  std::string hashes;
  for (const char* file : {"session.toml", "prosthesis.csv", "markers.csv", "cop.csv", "events.csv"}) {
    if (std::filesystem::exists(dir / file)) hashes += datasets::HashFileFnv1a64(dir / file);
  }
  l.hash = datasets::Fnv1a64Hex(hashes);
  return l;
}

void Run(const CompareArgs& a) {
  datasets::OutputGuard guard(a.force);
  for (const auto& s : a.sessions) guard.Input(s, "session");
  for (const auto& b : a.baselines) guard.Input(b, "--baseline");
  guard.OutputDirectory("--out", a.out).Check();
  gait::AnalysisOptions analysis;
  if (!a.events.empty()) analysis.events = gait::ParseEventMethod(a.events);
  analysis.strides = gait::ParseStrideRule(a.drop_first, a.keep);
  gait::StabilityOptions stability;
  stability.time_normalisation =
      gait::ParseTimeNormalisation(a.lyapunov_normalisation, "--lyapunov-normalisation");
  std::vector<Loaded> base_in, trial_in;
  for (const auto& b : a.baselines) base_in.push_back(Read(b));
  for (const auto& s : a.sessions) trial_in.push_back(Read(s));
  std::vector<gait::Trial> baselines, trials;
  auto analyse = [&](const std::vector<Loaded>& in, std::vector<gait::Trial>* out,
                     const std::map<std::string, gait::SubjectEmbedding>* fixed) {
    out->clear();
    for (const Loaded& l : in) {
      const gait::StabilityOptions so =
          fixed ? gait::WithEmbedding(stability, fixed->at(l.session.meta.subject.id)) : stability;
      out->push_back(gait::AnalyseTrial(l.session, l.path, l.hash, analysis, so));
      const gait::Trial& t = out->back();
      if (!a.quiet) {
        std::fprintf(stderr, "ankletune compare: %s: %s, %s, %s, %zu of %zu strides kept (first %zu dropped)\n",
                     l.path.c_str(), t.subject.c_str(), t.terrain.c_str(), t.controller.c_str(), t.strides.kept,
                     t.strides.total, t.strides.dropped_first);
      }
    }
  };
  analyse(base_in, &baselines, nullptr);
  analyse(trial_in, &trials, nullptr);
  gait::CompareOptions options;
  options.alpha = a.alpha;
  if (a.embedding == "per-subject") {
    std::vector<const gait::Trial*> all;
    for (const auto& t : baselines) all.push_back(&t);
    for (const auto& t : trials) all.push_back(&t);
    options.subject_embeddings = gait::ChooseSubjectEmbeddings(all);
    analyse(base_in, &baselines, &options.subject_embeddings);
    analyse(trial_in, &trials, &options.subject_embeddings);
  }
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
  cmd->add_option("--drop-first", args->drop_first,
                  "strides dropped at the start: auto (the shared rule of analyze, compare and tune, "
                  "gait/stride_rule.h) or N")
      ->capture_default_str();
  cmd->add_option("--keep", args->keep, "strides kept after those")->capture_default_str();
  cmd->add_option("--embedding", args->embedding,
                  "per-trial (each trial its own delay and dimension) or per-subject (one delay and "
                  "dimension per direction for all trials of a subject, recorded in comparison.json)")
      ->capture_default_str()
      ->check(CLI::IsMember({"per-trial", "per-subject"}));
  cmd->add_flag("-q,--quiet", args->quiet, "print nothing on success");
  cmd->add_flag("--force", args->force, "replace an existing output directory even if it holds files no ankletune command wrote");
  cmd->callback([args] { Run(*args); });
}

const CommandRegistrar reg("compare", &Setup);

}  // namespace
}  // namespace ankletune::app
