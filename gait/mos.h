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
#pragma once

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
  size_t skipped = 0;  // kept cycles without a loaded, finite sample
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

}  // namespace ankletune::gait
