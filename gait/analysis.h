// One session in, the analysis.json the paper's Results report out: events,
// per-stride table with exclusions, mean curves of the prosthetic ankle,
// quasi-stiffness along stance, phase portraits (and, appended by the
// stability code, CoM / MOS / Lyapunov fields). Every field is documented in
// gait/README.md; users script against them, so names are stable.
//
// Quasi-stiffness is estimated in ident/ (ident/quasi_stiffness.h), which
// depends on gait/, not the other way round: the caller passes the estimator
// in AnalysisOptions::quasi_stiffness (app/cmd_analyze.cpp passes
// ident::QuasiStiffnessJson). Without one, analysis.json says so explicitly.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "datasets/session.h"
#include "gait/cycles.h"
#include "gait/events.h"
#include "gait/pipeline.h"

namespace ankletune::gait {

// Prosthetic-ankle curves of the kept strides, what quasi-stiffness needs.
struct StanceCurves {
  // One row per kept stride: stance (first stance_fraction of the cycle)
  // resampled to 101 points, 0 % .. 100 % of stance.
  std::vector<std::vector<double>> angle_rad;
  std::vector<std::vector<double>> moment_nm;
  // AC desired stiffness (N·m/rad) when the session ran the admittance
  // controller, for the tracking error.
  std::optional<double> k_d_nm_per_rad;
};

using QuasiStiffnessEstimator = std::function<nlohmann::json(const StanceCurves&)>;

struct AnalysisOptions {
  // Event source; unset = force mat if present, else markers, else prosthesis.
  std::optional<EventMethod> events;
  PipelineParameters pipeline;
  EventOptions event_options;
  StrideOptions strides;
  size_t cycle_points = 101;
  // Fewest kept strides on the prosthetic side before the analysis fails.
  size_t min_kept_strides = 5;
  QuasiStiffnessEstimator quasi_stiffness;
  // Append the stability fields (com, mos, lyapunov; gait/stability.h).
  // Lyapunov exponents dominate the cost of a long session; false skips
  // them all and analysis.json says so.
  bool stability = true;
  bool IsValid(std::string* error) const;
};

// Everything an analysis computed, for callers that need more than JSON
// (the stability code, benchmarks, tests).
struct SessionAnalysis {
  PreprocessedSession pre;
  EventMethod method = EventMethod::kForceMat;
  GaitEvents events;
  std::vector<Stride> strides[2];     // per side
  StrideReport report[2];
  StanceCurves stance;                // prosthetic side
};

// Preprocess, detect events, segment strides. Throws datasets::InputError
// for a missing channel, no events, or fewer than min_kept_strides strides.
SessionAnalysis RunAnalysis(const datasets::Session& session, const AnalysisOptions& options);

// The full analysis.json object (tool_version, session, events, strides,
// mean_curves, quasi_stiffness, phase_portrait, event_agreement, warnings).
nlohmann::json AnalyzeSession(const datasets::Session& session, const AnalysisOptions& options);

// CSV tables of the curves (name -> content): mean_curves.csv,
// quasi_stiffness.csv, phase_portrait.csv, strides.csv.
std::vector<std::pair<std::string, std::string>> AnalysisCsvs(const nlohmann::json& analysis);

}  // namespace ankletune::gait
