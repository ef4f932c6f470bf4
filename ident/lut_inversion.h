// Per-node Newton inversions of a fitted moment surface M = S(x, q):
//   LUT2: q_u(x) with S(x, q_u) = 0        (the paper's unloaded angle, eq. 7)
//   LUT3: x(q, M) with S(x, q) = M          (the feed-forward table, eq. 9)
// Newton steps on the spline with a bisection fallback inside a bracket
// (S is monotone in x by construction of the fit, and in q near M = 0 on a
// series-elastic ankle); when no root lies in the searched interval the
// solve continues on the end polynomial and reports `extrapolated`.
#pragma once

#include "ident/bspline_surface.h"

namespace ankletune::ident {

struct InversionResult {
  double value = 0.0;
  bool converged = false;
  bool extrapolated = false;  // the root is outside [lo, hi]
  double residual_nm = 0.0;   // S(root) - target
};

inline constexpr double kInversionTolerance_nm = 1e-9;

// Solves S(x, q) = moment_nm for x, searching [x_lo, x_hi] first.
InversionResult SolveMotorPosition(const BsplineSurface& s, double ankle_angle_rad,
                                   double moment_nm, double x_lo, double x_hi);
// Solves S(x, q) = 0 for q, searching [q_lo, q_hi] first.
InversionResult SolveUnloadedAngle(const BsplineSurface& s, double motor_position_m,
                                   double q_lo, double q_hi);

}  // namespace ankletune::ident
