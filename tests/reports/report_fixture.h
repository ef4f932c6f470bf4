// Result directories for the reports tests and benchmark, made from the
// kinematic session generator (datasets/synth) through the same library
// calls the `analyze` and `compare` commands make, so the report is
// exercised on real analysis.json / comparison.json layouts.
#pragma once

#include <filesystem>
#include <limits>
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
  options.strides = gait::ParseStrideRule("5", 175);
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
  options.strides = gait::ParseStrideRule("5", 175);
  std::vector<gait::Trial> baselines, trials;
  unsigned seed = 100;
  for (int s = 0; s < subjects; ++s) {
    const std::string subject = "S" + std::to_string(s + 1);
    for (int t = -1; t < per_subject; ++t) {
      const bool ac = t >= 0;
      const double k_d = 10.0 + 5.0 * (t % 3);
      const datasets::Session session = MakeSession(TrialOptions(seed++, ac, ac ? k_d : 0.0, strides), subject);
      (ac ? trials : baselines)
          .push_back(gait::AnalyseTrial(session, subject + (ac ? "_ac" + std::to_string(t) : "_tc"), "0", options, {}));
    }
  }
  const nlohmann::json c = gait::CompareTrials(trials, baselines);
  datasets::WriteFileAtomic(dir / "comparison.json", c.dump(1));
  return dir;
}

// A two-terrain study as the paper's (TC rigid; TC, AC 10, AC 15, AC 20 on
// 63 and on 25 kN/m) for `subjects` subjects: <root>/study/comparison
// (comparison.json) and <root>/study/<subject>_<terrain>_<controller>
// (analysis.json) for the first subject's trials. Admittance trials sway
// less the stiffer they are, so the Δλ and MOS differ between controllers.
inline std::vector<std::filesystem::path> WriteStudy(const std::filesystem::path& root, int subjects = 2,
                                                     size_t strides = 60) {
  const std::filesystem::path base = root / "study";
  std::vector<std::filesystem::path> dirs;
  gait::AnalysisOptions options;
  options.quasi_stiffness = ident::MakeQuasiStiffnessEstimator();
  // Short windows so that each trial has several (a within-trial SD).
  gait::StabilityOptions stability;
  stability.windows.window_strides = 30;
  stability.windows.n_windows = 6;
  std::vector<gait::Trial> baselines, trials;
  unsigned seed = 300;
  struct Condition {
    double k_n_per_m;  // 0 = rigid
    double k_d;        // 0 = TC
  };
  const Condition conditions[] = {{0, 0}, {63000, 0}, {63000, 10}, {63000, 15}, {63000, 20},
                                  {25000, 0}, {25000, 10}, {25000, 15}, {25000, 20}};
  for (int s = 0; s < subjects; ++s) {
    const std::string subject = "S" + std::to_string(s + 1);
    for (const Condition& c : conditions) {
      datasets::synth::SessionGeneratorOptions o = TrialOptions(seed++, c.k_d > 0, c.k_d, strides);
      o.ml_sway_m = 0.025 - 0.0002 * c.k_d - (c.k_n_per_m == 25000 ? 0.002 : 0.0) + 0.001 * s;
      o.step_width_m = 0.18 + 0.002 * c.k_d;
      datasets::Session session = MakeSession(o, subject);
      const double k = c.k_n_per_m > 0 ? c.k_n_per_m : std::numeric_limits<double>::infinity();
      session.meta.terrain.k_left_n_per_m = session.meta.terrain.k_right_n_per_m = k;
      const std::string tag = subject + "_" + (c.k_n_per_m > 0 ? std::to_string(static_cast<int>(c.k_n_per_m / 1000)) : std::string("rigid")) +
                              "_" + (c.k_d > 0 ? "ac" + std::to_string(static_cast<int>(c.k_d)) : std::string("tc"));
      (c.k_d > 0 ? trials : baselines).push_back(gait::AnalyseTrial(session, tag, "0", options, stability));
      if (s == 0 && c.k_n_per_m > 0) {
        const std::filesystem::path dir = base / tag;
        std::filesystem::create_directories(dir);
        datasets::WriteFileAtomic(dir / "analysis.json", gait::AnalyzeSession(session, options).dump(1));
        dirs.push_back(dir);
      }
    }
  }
  const std::filesystem::path dir = base / "comparison";
  std::filesystem::create_directories(dir);
  datasets::WriteFileAtomic(dir / "comparison.json", gait::CompareTrials(trials, baselines).dump(1));
  dirs.insert(dirs.begin(), dir);
  return dirs;
}

}  // namespace ankletune::reports::testing
