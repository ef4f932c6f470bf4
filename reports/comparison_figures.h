// The paper's stability-measure figures from a comparison.json
// (gait/compare.h), laid out as its Results figures:
//   Δλ: rows λ_S, λ_L; one panel per compared terrain; x = direction (ML,
//     AP, VT); per controller a bar (average across subjects) in the
//     paper's colour (reports/paper_style.h) and per subject a marker of its
//     shape with error bars = that trial's within-trial SD over windows;
//     * over a marker when the rank-sum p against TC is below alpha.
//   MOS: one panel per direction (ML, AP) and side (left, right), each with
//     its own axis; x = terrain; per controller a bar = mean over cycles
//     pooled across subjects with ± SD error bars; * when p < alpha.
// Compute (ReadComparison: plain numbers) first, then the Plots.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "reports/plot.h"

namespace ankletune::reports {

struct ControllerValue {
  std::string terrain, key, subject;  // key: reports/paper_style.h ControllerKey
  double value = 0.0, sd = 0.0;
  bool star = false;
};

struct ComparisonData {
  std::vector<std::string> terrains;        // in comparison order
  std::vector<std::string> subjects;        // in comparison order
  std::vector<std::string> keys;            // paper order
  std::vector<ControllerValue> delta[2][3];      // [λ_S, λ_L][ml, ap, vt]: per non-baseline trial
  std::vector<ControllerValue> delta_mean[2][3]; // same, averages across subjects
  std::vector<ControllerValue> mos[2][2];        // [ml, ap][left, right]: averages (all rows when none)
  std::string stride_rule;                       // comparison.json stride_rule.text, or ""
  std::string embedding;                         // comparison.json embedding.note, or ""
};

// λ marks: p_s / p_l against `alpha`, else significant_s / significant_l.
ComparisonData ReadComparison(const nlohmann::json& comparison, double alpha);

// The Δλ figure (empty when no trial has a finite Δλ) and the MOS figure
// (empty when there are no margins); `name_delta` / `name_mos` are the
// figure names, `src` the result directory for captions.
std::vector<Plot> ComparisonPlots(const ComparisonData& data, const std::string& name_delta,
                                  const std::string& name_mos, const std::string& src, double alpha,
                                  const std::vector<std::string>& all_keys);

}  // namespace ankletune::reports
