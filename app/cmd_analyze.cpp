// `ankletune analyze SESSION_DIR --out DIR [--events forcemat|markers|prosthesis]
//  [--drop-first auto|N] [--keep N] [--bootstrap N] [--no-stability]
//  [--lyapunov-normalisation run|stride] [--mos-ap paper|treadmill]`: gait events, strides,
// prosthetic-ankle mean curves, quasi-stiffness, phase portraits and the
// stability measures of one session (gait/analysis.h, ident/quasi_stiffness.h).
// Writes DIR/analysis.json (fields in gait/README.md) and the CSVs through an
// AtomicDirectory: DIR appears complete or not at all.
//
// Defaults suit the lab's real trials as well as the paper's 200-stride ones:
// --drop-first auto drops the paper's 25 transients only when 200 strides are
// there to leave its 175, and a trial with fewer than 5 kept strides (a few
// overground steps) is analysed per step instead of refused.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "app/command.h"
#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"
#include "datasets/input_error.h"
#include "datasets/output_guard.h"
#include "datasets/session_io.h"
#include "gait/analysis.h"
#include "ident/quasi_stiffness.h"

namespace ankletune::app {
namespace {

struct AnalyzeArgs {
  std::string session;
  std::string out;
  std::string events;  // empty = automatic
  std::string drop_first = "auto";
  size_t keep = 175;
  size_t bootstrap = 200;
  bool no_stability = false;
  bool force = false;
  std::string lyapunov_normalisation = "run";
  std::string mos_ap;  // empty = the session's
};

void Run(const AnalyzeArgs& a) {
  const std::filesystem::path dir(a.session);
  if (!std::filesystem::is_directory(dir)) {
    throw datasets::InputError(a.session + ": not a session directory");
  }
  datasets::OutputGuard(a.force).Input(dir, "session").OutputDirectory("--out", a.out).Check();
  const datasets::Session session = datasets::ReadSession(dir);

  gait::AnalysisOptions options;
  if (!a.events.empty()) options.events = gait::ParseEventMethod(a.events);
  options.strides = gait::ParseStrideRule(a.drop_first, a.keep);
  options.allow_short_trial = true;
  ident::QuasiStiffnessOptions qs;
  qs.bootstrap_samples = a.bootstrap;
  options.quasi_stiffness = ident::MakeQuasiStiffnessEstimator(qs);
  options.stability = !a.no_stability;
  options.lyapunov_dimension_sensitivity = true;
  options.lyapunov_time_normalisation =
      gait::ParseTimeNormalisation(a.lyapunov_normalisation, "--lyapunov-normalisation");
  if (!a.mos_ap.empty()) options.xcom_ap_form = gait::ParseXcomApForm(a.mos_ap, "--mos-ap");
  std::string why;
  if (!options.IsValid(&why)) throw datasets::InputError(why);

  nlohmann::json analysis = gait::AnalyzeSession(session, options);
  nlohmann::json inputs;
  inputs["session_dir"] = std::filesystem::absolute(dir).lexically_normal().string();
  for (const char* file :
       {"session.toml", "prosthesis.csv", "markers.csv", "cop.csv", "events.csv"}) {
    if (std::filesystem::exists(dir / file)) {
      inputs["fnv1a64"][file] = datasets::HashFileFnv1a64(dir / file);
    }
  }
  analysis["inputs"] = inputs;
  analysis["options"] = {{"events", a.events.empty() ? "auto" : a.events},
                         {"drop_first", a.drop_first},
                         {"keep", a.keep},
                         {"bootstrap", a.bootstrap},
                         {"stability", !a.no_stability},
                         {"lyapunov_normalisation", a.lyapunov_normalisation},
                         {"mos_ap", a.mos_ap.empty() ? "session" : a.mos_ap}};

  datasets::AtomicDirectory out(a.out);
  datasets::WriteFileAtomic(out.staging() / "analysis.json", analysis.dump(2) + "\n");
  std::string files = "analysis.json";
  for (const auto& [name, content] : gait::AnalysisCsvs(analysis)) {
    datasets::WriteFileAtomic(out.staging() / name, content);
    files += " " + name;
  }
  out.Commit();

  const std::string side = analysis["session"]["prosthetic_side"];
  const auto& summary = analysis["strides"]["summary"][side];
  std::printf("wrote %s: %s\n", a.out.c_str(), files.c_str());
  std::printf("strides: %s\n", analysis["strides"]["rule"]["text"].get<std::string>().c_str());
  std::printf("events: %s; %s (prosthetic) side: %zu strides detected, %zu kept (%zu asked)\n",
              analysis["events"]["method"].get<std::string>().c_str(), side.c_str(),
              summary["detected"].get<size_t>(), summary["kept"].get<size_t>(),
              summary["asked"].get<size_t>());
  const auto& q = analysis["quasi_stiffness"];
  if (q.value("computed", false) && q["at_60pct_stance_nm_per_deg"].is_number()) {
    std::printf("quasi-stiffness: %.2f N·m/deg at 60 %% stance [%.2f, %.2f], mean 20-85 %% %.2f\n",
                q["at_60pct_stance_nm_per_deg"].get<double>(),
                q["at_60pct_stance_ci_nm_per_deg"][0].is_number()
                    ? q["at_60pct_stance_ci_nm_per_deg"][0].get<double>() : 0.0,
                q["at_60pct_stance_ci_nm_per_deg"][1].is_number()
                    ? q["at_60pct_stance_ci_nm_per_deg"][1].get<double>() : 0.0,
                q["mean_20_85_nm_per_deg"].get<double>());
  }
  if (analysis.contains("controlled_dorsiflexion") &&
      analysis["controlled_dorsiflexion"].value("computed", false)) {
    const auto& cd = analysis["controlled_dorsiflexion"];
    std::printf("controlled dorsiflexion (%s): %.2f N·m/deg median [IQR %.2f, %.2f] over %zu stances\n",
                cd["side"].get<std::string>().c_str(), cd["median_nm_per_deg"].get<double>(),
                cd["iqr_nm_per_deg"][0].get<double>(), cd["iqr_nm_per_deg"][1].get<double>(),
                cd["n_stances"].get<size_t>());
  }
  if (analysis.contains("short_trial")) {
    std::printf("short trial: analysed per step (%s)\n",
                analysis["short_trial"]["reason"].get<std::string>().c_str());
  }
  if (analysis.contains("com") && analysis["com"]["l_m"].is_number()) {
    std::printf("l = %.3f m over %zu foot strikes\n", analysis["com"]["l_m"].get<double>(),
                analysis["com"]["n_strikes"].get<size_t>());
  }
  if (analysis.contains("mos")) {
    for (const char* s : {"left", "right"}) {
      if (!analysis["mos"].contains(s)) continue;
      const auto& m = analysis["mos"][s];
      if (!m["ml_mm"]["mean"].is_number()) {
        std::printf("MOS %s: none\n", s);
        continue;
      }
      std::printf("MOS %s: ML %.1f ± %.1f mm, AP %.1f ± %.1f mm over %zu %s\n", s,
                  m["ml_mm"]["mean"].get<double>(), m["ml_mm"]["sd"].get<double>(),
                  m["ap_mm"]["mean"].get<double>(), m["ap_mm"]["sd"].get<double>(),
                  m["n_cycles"].get<size_t>(),
                  analysis["mos"].contains("basis") ? "foot contacts" : "strides");
    }
  }
  if (analysis.contains("lyapunov")) {
    for (const char* d : {"ml", "ap", "vt"}) {
      const auto& l = analysis["lyapunov"];
      if (!l.contains(d) || !l[d].contains("lambda_s")) continue;
      std::printf("lambda %s: S %.3f, L %.3f /stride (%zu window(s) of %zu strides)\n", d,
                  l[d]["lambda_s"]["mean"].get<double>(), l[d]["lambda_l"]["mean"].get<double>(),
                  l[d]["n_windows"].get<size_t>(), l[d]["window_strides"].get<size_t>());
    }
  }
  for (const auto& w : analysis["warnings"]) {
    std::fprintf(stderr, "ankletune analyze: warning: %s\n", w.get<std::string>().c_str());
  }
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<AnalyzeArgs>();
  CLI::App* cmd = root.add_subcommand(
      "analyze", "Gait events, strides, quasi-stiffness and phase portraits of one session");
  cmd->add_option("session", args->session, "session directory (datasets/ format)")->required();
  cmd->add_option("--out", args->out, "output directory (replaced atomically; refused if it holds files no ankletune command wrote, unless --force)")->required();
  cmd->add_option("--events", args->events,
                  "event source: forcemat, markers, prosthesis or recorded (the session's "
                  "events.csv, as imported) (default: forcemat if present, else markers, else "
                  "prosthesis)");
  cmd->add_option("--drop-first", args->drop_first,
                  "strides dropped at the start (transients): N, or auto = the shared rule "
                  "(gait/stride_rule.h): the paper's 25 when enough strides remain for --keep, "
                  "fewer otherwise (stated in the output)")
      ->capture_default_str();
  cmd->add_option("--keep", args->keep, "strides kept after those")->capture_default_str();
  cmd->add_option("--bootstrap", args->bootstrap, "bootstrap resamples for the CI")
      ->capture_default_str();
  cmd->add_flag("--no-stability", args->no_stability,
                "skip the com / mos / Lyapunov fields (the slow part of a long session)");
  cmd->add_option("--lyapunov-normalisation", args->lyapunov_normalisation,
                  "time normalisation of the CoM velocity before the Lyapunov exponents: run "
                  "(the strides' whole span resampled uniformly, the paper's) or stride (every "
                  "stride to the same number of samples)")
      ->capture_default_str();
  cmd->add_option("--mos-ap", args->mos_ap,
                  "XcoM_AP of the margins of stability: paper (eq. 6 in the lab frame) or "
                  "treadmill (Hof: the belt speed, session speed_m_per_s, added to the CoM "
                  "velocity; a treadmill MOS_AP comparable with an overground one) (default: "
                  "session.toml mos_ap, else paper)");
  cmd->add_flag("--force", args->force, "replace an existing output directory even if it holds files no ankletune command wrote");
  cmd->callback([args] { Run(*args); });
}

static CommandRegistrar reg("analyze", &Setup);

}  // namespace
}  // namespace ankletune::app
