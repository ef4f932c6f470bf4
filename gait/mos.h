// Margins of stability per gait cycle and side.
//
// The paper (Methods, "Margins of Stability", eqs. 7-10, after Hof 2007 and
// Curtze et al. 2024): within each gait cycle k of side s (foot strike to
// the next foot strike of the same foot), over the samples i where that
// foot's CoP exists (the foot is loaded),
//   MOS_ML(k) = min_i |CoP_ML(i) − XcoM_ML(i)|
//   MOS_AP(k) = max_i |CoP_AP(i) − XcoM_AP(i)|
// and, as a second ML column, Hof's signed margin at foot strike (the first
// loaded sample of the cycle):
//   MOS_ML,signed(k) = σ_s · (CoP_ML − XcoM_ML),
// σ_s = +1 if that foot lies on the +x side of the CoM during stance, −1
// otherwise (taken from the data: the sign of the median over cycles of the
// mean CoP_ML − CoM_ML), so a positive value means the XcoM is inside the
// base of support. Mean ± SD over cycles in the caller.
// Inputs share one clock (the force mat resampled to the marker rate).
//
// MarginsPerStep applies the same definitions to single foot contacts
// (stance, foot strike to toe-off: gait/cycles.h FootContacts), which is what
// a short overground trial has: a few steps on the plates and no complete
// stride sequence.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "datasets/session.h"
#include "gait/cycles.h"

namespace ankletune::gait {

struct SideMargins {
  std::vector<double> ml_m, ap_m, ml_signed_m;  // one per analysed cycle
  std::vector<double> cycle_start_s;
  double lateral_sign = 1.0;
  // Kept cycles without a loaded, finite sample, or whose stance (strike to
  // the stride's toe-off, when known) the CoP covers less than
  // kMinLoadedFraction of (see MarginsPerStep).
  size_t skipped = 0;
};

// cop_ml/cop_ap: this foot's CoP (NaN when unloaded); xcom_*, com_ml: on the
// same clock `time_s`. Uses the kept strides only. Throws
// datasets::InputError on size mismatch.
SideMargins MarginsOfStability(const std::vector<double>& time_s,
                               const std::vector<double>& cop_ml_m,
                               const std::vector<double>& cop_ap_m,
                               const std::vector<double>& xcom_ml_m,
                               const std::vector<double>& xcom_ap_m,
                               const std::vector<double>& com_ml_m,
                               const std::vector<Stride>& strides);

// The margins of one foot contact. The paper's min / max run over the
// contact's samples with a finite CoP; a contact whose CoP covers less than
// min_loaded_fraction of its samples (the foot partly off the plate, a CoP
// the import dropped) is skipped with the reason, because a margin over part
// of a stance understates MOS_AP and may miss the MOS_ML minimum.
struct StepMargin {
  datasets::Side side = datasets::Side::kLeft;
  double strike_s = 0.0, toe_off_s = 0.0;
  size_t samples = 0;             // on the clock, strike to toe-off inclusive
  double loaded_fraction = 0.0;   // of those, with a finite CoP
  double ml_m = datasets::kNaN, ap_m = datasets::kNaN, ml_signed_m = datasets::kNaN;
  // ML, AP: CoM and XcoM at the contact's first sample (the strike, to
  // within one sample), the CoP at its first loaded sample (the smoothed CoP
  // starts a few samples after the strike): what the margins are made of.
  std::array<double, 2> com_m{datasets::kNaN, datasets::kNaN};
  std::array<double, 2> xcom_m{datasets::kNaN, datasets::kNaN};
  std::array<double, 2> cop_m{datasets::kNaN, datasets::kNaN};
  double lateral_sign = 1.0;      // σ of this side (see above)
  std::string skipped;            // why there are no margins; empty when computed
};

// The CoP's 10-sample moving average (gait/pipeline.h) propagates NaN, so it
// trims about 5 samples off each end of a loaded run: a 0.5-0.7 s stance
// measured whole shows 80-85 % of its samples loaded. 60 % keeps those and
// still refuses a foot that left the plate for half its stance.
inline constexpr double kMinLoadedFraction = 0.6;

// One entry per contact, in order. σ of the signed margin is taken per side
// from that side's computed contacts, as above. Throws datasets::InputError
// on size mismatch or min_loaded_fraction outside (0, 1].
std::vector<StepMargin> MarginsPerStep(const std::vector<double>& time_s,
                                       const std::vector<double>& cop_ml_m,
                                       const std::vector<double>& cop_ap_m,
                                       const std::vector<double>& com_ml_m,
                                       const std::vector<double>& com_ap_m,
                                       const std::vector<double>& xcom_ml_m,
                                       const std::vector<double>& xcom_ap_m,
                                       const std::vector<FootContact>& contacts,
                                       double min_loaded_fraction = kMinLoadedFraction);

}  // namespace ankletune::gait
