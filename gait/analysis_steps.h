// Per-step measures of an analysed session: l over given foot strikes and
// CoM / XcoM / MOS per foot contact (gait/mos.h MarginsPerStep), on the
// clocks gait/stability.cpp uses; their analysis.json block (`steps`, same
// table as steps.csv) and, for a short trial, the stability fields computed
// from them (same schema as gait/stability.h writes, plus `basis`).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gait/analysis.h"
#include "gait/com.h"
#include "gait/mos.h"

namespace ankletune::gait {

struct Steps {
  std::optional<PendulumLength> l;
  std::string heel_marker;
  std::string com_error;   // no CoM or l: nothing per step
  std::string mos_error;   // CoM and l, but no margins
  std::vector<StepMargin> margins;
  size_t n_contacts[2] = {0, 0};
};

Steps ComputeSteps(const SessionAnalysis& a, const std::vector<double>& strikes_for_l);

// analysis.json `steps`; side_notes[side] gets the sentence (if any) that
// also goes to `warnings` and mos.<side>.note.
nlohmann::json StepsJson(const Steps& st, const std::string& basis, nlohmann::json* warnings,
                         std::string side_notes[2]);

void AppendShortTrialStability(const SessionAnalysis& a, const Steps& st,
                               const std::string side_notes[2], nlohmann::json* out);

}  // namespace ankletune::gait
