// Figures from analysed trials (analysis.json, gait/analysis.h), laid out as
// the paper's:
//   moment-angle: one figure per terrain overlaying every trial on it (TC
//     and AC 10/15/20; one panel per subject when there are several),
//     stance solid, swing dashed, in the controller's colour; foot strike,
//     20 % and 85 % of stance marked with three different symbols (circle,
//     triangle, square: the quasi-stiffness window's ends);
//   divergence: one figure per direction, one panel per terrain, each
//     trial's mean ln distance ± SD band in its controller's colour, the λ_S
//     fit dashed and the λ_L fit dotted over their stride ranges;
//   quasi-stiffness (20-85 % of stance, CI band, dashed K_d) and phase
//     portrait (cycles faint, mean bold), one per trial;
//   the λ sensitivity to the embedding dimension (λ at d − 1, d, d + 1), a
//     table.
// ReadTrial computes plain numbers; the *Plots functions draw them.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "reports/plot.h"
#include "reports/result_set.h"
#include "reports/tables.h"

namespace ankletune::reports {

struct Fit {
  double from = 0, to = 0, slope = 0, intercept = 0;
  bool ok = false;
};

struct TrialData {
  std::string src, subject, terrain, controller, key;  // key: paper_style.h ControllerKey
  std::string stride_rule;                              // strides.rule.text, or ""
  double strides_detected = 0, strides_dropped = 0, strides_kept = 0;
  // Mean moment-angle curve over the cycle; stance ends at stance_end_pct.
  std::vector<double> pct, angle_deg, moment_nm;
  double stance_end_pct = 60.0;
  // Quasi-stiffness along stance.
  std::vector<double> qs_pct, qs, qs_lo, qs_hi;
  double k_d = 0.0;  // NaN when not AC
  // Phase portrait: cycles (NaN separates them) and the mean orbit.
  std::vector<double> pp_angle, pp_velocity, pp_mean_angle, pp_mean_velocity;
  struct Direction {
    std::vector<double> t, mean, sd;
    Fit short_fit, long_fit;
    double lambda_s = 0, lambda_l = 0, delay = 0, dim = 0;
    std::vector<double> sens_dims, sens_s, sens_l;  // λ at d − 1, d, d + 1
  };
  std::array<Direction, 3> dir;
};

TrialData ReadTrial(const ResultDir& r);

// One Plot per terrain; names from `name(stem)`; notes for trials without curves.
std::vector<Plot> MomentAnglePlots(const std::vector<TrialData>& trials, const std::vector<std::string>& all_keys,
                                   const std::function<std::string(const std::string&)>& name,
                                   std::vector<std::string>* notes);
std::vector<Plot> DivergencePlots(const std::vector<TrialData>& trials, const std::vector<std::string>& all_keys,
                                  const std::function<std::string(const std::string&)>& name,
                                  std::vector<std::string>* notes);
// Quasi-stiffness and phase portrait of one trial (0, 1 or 2 plots).
std::vector<Plot> TrialPlots(const TrialData& t, const std::vector<std::string>& all_keys,
                             const std::function<std::string(const std::string&)>& name,
                             std::vector<std::string>* notes);

// λ_S and λ_L at d − 1, d, d + 1 per trial and direction; no rows when no
// analysis has dimension_sensitivity.
Table SensitivityTable(const std::vector<TrialData>& trials);

}  // namespace ankletune::reports
