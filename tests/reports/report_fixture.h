// Result directories for the reports tests and benchmark, made from the
// kinematic session generator (datasets/synth) through the same library
// calls the `analyze` and `compare` commands make, so the report is
// exercised on real analysis.json / comparison.json layouts.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets/atomic_file.h"
#include "datasets/synth/session_generator.h"
#include "gait/analysis.h"
#include "gait/compare.h"
#include "gait/stability.h"
#include "ident/quasi_stiffness.h"

namespace ankletune::reports::testing {

inline datasets::synth::SessionGeneratorOptions TrialOptions(unsigned seed,
                                                             bool admittance, double k_d_nm_per_deg,
                                                             size_t strides) {
  datasets::synth::SessionGeneratorOptions o;
  o.seed = seed;
  o.strides = strides;
  o.controller = admittance ? datasets::ControllerKind::kAdmittance : datasets::ControllerKind::kTibia;
  o.k_d_nm_per_rad = k_d_nm_per_deg * 57.29577951308232;
  if (admittance) o.quasi_stiffness_nm_per_rad = k_d_nm_per_deg * 57.29577951308232;
  // Admittance trials sway a little less mediolaterally (a visible effect).
  o.ml_sway_m = admittance ? 0.022 : 0.025;
  return o;
}

inline datasets::Session MakeSession(const datasets::synth::SessionGeneratorOptions& o,
                                     const std::string& subject) {
  datasets::Session s = datasets::synth::GenerateSession(o).session;
  s.meta.subject.id = subject;
  return s;
}

// Writes <root>/analysis/analysis.json for one AC session.
inline std::filesystem::path WriteAnalysisDir(const std::filesystem::path& root, size_t strides = 60) {
  const std::filesystem::path dir = root / "analysis";
  std::filesystem::create_directories(dir);
  gait::AnalysisOptions options;
  options.strides.drop_first = 5;
  options.quasi_stiffness = ident::MakeQuasiStiffnessEstimator();
  const datasets::Session s = MakeSession(TrialOptions(11, true, 15.0, strides), "S1");
  const nlohmann::json a = gait::AnalyzeSession(s, options);
  datasets::WriteFileAtomic(dir / "analysis.json", a.dump(1));
  return dir;
}

// Writes <root>/comparison/comparison.json: `subjects` subjects, each with a
// TC baseline and `per_subject` AC trials (K_d 10, 15, 20, ...).
inline std::filesystem::path WriteComparisonDir(const std::filesystem::path& root, int subjects = 2,
                                                int per_subject = 2, size_t strides = 60) {
  const std::filesystem::path dir = root / "comparison";
  std::filesystem::create_directories(dir);
  gait::AnalysisOptions options;
  options.strides.drop_first = 5;
  std::vector<gait::Trial> baselines, trials;
  unsigned seed = 100;
  for (int s = 0; s < subjects; ++s) {
    const std::string subject = "S" + std::to_string(s + 1);
    for (int t = -1; t < per_subject; ++t) {
      const bool ac = t >= 0;
      const double k_d = 10.0 + 5.0 * (t % 3);
      const datasets::Session session = MakeSession(TrialOptions(seed++, ac, ac ? k_d : 0.0, strides), subject);
      gait::Trial trial;
      trial.path = subject + (ac ? "_ac" + std::to_string(t) : "_tc");
      trial.input_hash = "0";
      trial.subject = subject;
      trial.terrain = gait::TerrainLabel(session.meta.terrain);
      trial.controller = gait::ControllerLabel(session.meta.controller);
      trial.stability = gait::ComputeStability(gait::RunAnalysis(session, options));
      (ac ? trials : baselines).push_back(trial);
    }
  }
  const nlohmann::json c = gait::CompareTrials(trials, baselines);
  datasets::WriteFileAtomic(dir / "comparison.json", c.dump(1));
  return dir;
}

}  // namespace ankletune::reports::testing
