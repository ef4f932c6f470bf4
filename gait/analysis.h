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
//
// Short trials (AnalysisOptions::allow_short_trial): an overground trial
// with a few steps on the plates has no run of 5 kept strides, but it does
// have what the paper's per-step measures need. Such a trial is analysed as
// far as it supports: events, their agreement, the stride table with
// reasons, l (com.l_m, eq. 6's pendulum length) over every detected
// prosthetic-side foot strike, CoM / XcoM / MOS per foot contact (mos.h
// MarginsPerStep); the stride-based parts (mean curves, phase portrait,
// quasi-stiffness, Lyapunov exponents) say why they are not available.
//
// analysis.json fields added here (on top of gait/README.md's):
//   short_trial.{reason, available, not_available}   only for a short trial
//   events.method_note        "" or why the automatic source became markers
//   strides.drop_first_auto, strides.summary.<side>.dropped_first (as used),
//       .drop_note (when auto dropped fewer than drop_first)
//   steps.l_m, steps.l_basis  (or steps.error)
//   steps.contacts[] {side, strike_s, toe_off_s, cop_coverage, and either
//       mos_ml_mm, mos_ap_mm, mos_ml_signed_mm, com_mm [ml, ap], xcom_mm
//       [ml, ap] (at the strike), cop_mm [ml, ap] (first loaded sample), or
//       skipped (why)}; the same table as steps.csv
//   steps.<side>.{n_contacts, n_with_margins, cop_stance_coverage, note}
//   mos.<side>.note           when a foot's CoP is missing for some contacts
//   mos.basis, com.basis      short trial: margins per contact, l over every
//                             detected prosthetic-side strike
//   lyapunov.note             "fewer strides than 150 were available: ..."
//   controlled_dorsiflexion   (sessions with an ankle log) {side, basis, method,
//       units, computed (+ reason), n_stances, skipped, median_nm_per_deg,
//       iqr_nm_per_deg [q1, q3], mean_nm_per_deg, sd_nm_per_deg,
//       per_stance_nm_per_deg[], phase_start/end_pct_of_stance}: the human
//       ankle's quasi-stiffness (moment-angle slope from the plantarflexion
//       peak of loading response to the dorsiflexion peak of stance)
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "datasets/session.h"
#include "gait/com.h"
#include "gait/cycles.h"
#include "gait/events.h"
#include "gait/pipeline.h"
#include "gait/stride_normalise.h"
#include "gait/stride_rule.h"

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
  // Event source; unset = force mat if present, else markers, else
  // prosthesis; and when the force mat leaves fewer than min_kept_strides
  // kept strides but the markers give more, the markers (method_note).
  std::optional<EventMethod> events;
  PipelineParameters pipeline;
  EventOptions event_options;
  // The shared stride rule (gait/stride_rule.h): every command analyses
  // with it unless told otherwise.
  StrideOptions strides = DefaultStrideRule();
  size_t cycle_points = 101;
  // Fewest kept strides on the prosthetic side for the stride-based parts.
  size_t min_kept_strides = 5;
  // Fewer kept strides than that: false throws InputError; true analyses
  // what the steps support (see the header comment) and says what is not
  // available and why. `ankletune analyze` sets it.
  bool allow_short_trial = false;
  QuasiStiffnessEstimator quasi_stiffness;
  // Append the stability fields (com, mos, lyapunov; gait/stability.h).
  // Lyapunov exponents dominate the cost of a long session; false skips
  // them all and analysis.json says so.
  bool stability = true;
  // How the CoM velocity is time-normalised for the Lyapunov exponents
  // (gait/stride_normalise.h); the paper resamples the whole run.
  TimeNormalisation lyapunov_time_normalisation = TimeNormalisation::kRun;
  // λ at d − 1 and d + 1 as well (lyapunov.<dir>.dimension_sensitivity,
  // gait/stability.h); `ankletune analyze` asks for it.
  bool lyapunov_dimension_sensitivity = false;
  // XcoM_AP of the margins (gait/com.h); unset = the session's
  // (session.toml mos_ap), else the paper's.
  std::optional<XcomApForm> xcom_ap_form;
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
  // Non-empty when the automatic event source changed: the force mat gave
  // fewer than min_kept_strides kept strides (frames whose load the import
  // could not give to one foot are NaN, and no strike is placed in them) and
  // the markers gave more.
  std::string method_note;
  // Non-empty when allow_short_trial let a trial with fewer than
  // min_kept_strides kept strides through: why the stride-based parts are
  // not available ("1 kept stride on the left ... at least 5 needed").
  std::string short_trial;
  // The XcoM_AP the margins use (options, else the session's, else paper);
  // kTreadmill adds session.meta.speed_m_per_s as the belt speed.
  XcomApForm xcom_ap_form = XcomApForm::kPaper;
};

// Preprocess, detect events, segment strides. Throws datasets::InputError
// for a missing channel, no events, or fewer than min_kept_strides strides
// (unless allow_short_trial).
SessionAnalysis RunAnalysis(const datasets::Session& session, const AnalysisOptions& options);

// The full analysis.json object (tool_version, session, events, strides,
// mean_curves, quasi_stiffness, phase_portrait, event_agreement, warnings,
// stability fields, steps, short_trial).
nlohmann::json AnalyzeSession(const datasets::Session& session, const AnalysisOptions& options);

// CSV tables of the curves (name -> content): mean_curves.csv,
// quasi_stiffness.csv, phase_portrait.csv, strides.csv, steps.csv.
std::vector<std::pair<std::string, std::string>> AnalysisCsvs(const nlohmann::json& analysis);

}  // namespace ankletune::gait
