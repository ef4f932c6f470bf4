// Newton inversions of the fitted surface (see lut_inversion.h).
#include "ident/lut_inversion.h"

#include <cmath>
#include <functional>
#include <utility>

namespace ankletune::ident {
namespace {

constexpr int kMaxIterations = 100;

// Root of f on [lo, hi] (safeguarded Newton with bisection) or, without a
// sign change, plain Newton from the better end on the continued polynomial.
InversionResult Solve(const std::function<double(double)>& f,
                      const std::function<double(double)>& df, double lo, double hi) {
  InversionResult r;
  double f_lo = f(lo), f_hi = f(hi);
  // A root on an end: the bracket update below keys on the sign of f_lo and
  // would walk away from a zero there.
  for (const auto& [end, f_end] : {std::pair{lo, f_lo}, std::pair{hi, f_hi}}) {
    if (std::abs(f_end) <= kInversionTolerance_nm) {
      r.value = end;
      r.residual_nm = f_end;
      r.converged = true;
      return r;
    }
  }
  const bool bracketed = (f_lo <= 0.0 && f_hi >= 0.0) || (f_lo >= 0.0 && f_hi <= 0.0);
  if (bracketed) {
    double v = 0.5 * (lo + hi);
    for (int it = 0; it < kMaxIterations; ++it) {
      const double fv = f(v);
      if (std::abs(fv) <= kInversionTolerance_nm) {
        r.converged = true;
        break;
      }
      if ((fv < 0.0) == (f_lo < 0.0)) {
        lo = v;
        f_lo = fv;
      } else {
        hi = v;
      }
      const double d = df(v);
      double next = d != 0.0 ? v - fv / d : 0.5 * (lo + hi);
      if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
      if (hi - lo <= 1e-15 * (1.0 + std::abs(v))) {
        v = next;
        r.converged = true;
        break;
      }
      v = next;
    }
    r.value = v;
  } else {
    r.extrapolated = true;
    double v = std::abs(f_lo) < std::abs(f_hi) ? lo : hi;
    for (int it = 0; it < kMaxIterations; ++it) {
      const double fv = f(v);
      if (std::abs(fv) <= kInversionTolerance_nm) {
        r.converged = true;
        break;
      }
      const double d = df(v);
      if (!(std::abs(d) > 0.0) || !std::isfinite(d)) break;
      v -= fv / d;
    }
    r.value = v;
  }
  r.residual_nm = f(r.value);
  r.converged = r.converged || std::abs(r.residual_nm) <= kInversionTolerance_nm;
  return r;
}

}  // namespace

InversionResult SolveMotorPosition(const BsplineSurface& s, double ankle_angle_rad,
                                   double moment_nm, double x_lo, double x_hi) {
  return Solve([&](double x) { return s.Evaluate(x, ankle_angle_rad) - moment_nm; },
               [&](double x) { return s.DerivativeX(x, ankle_angle_rad); }, x_lo, x_hi);
}

InversionResult SolveUnloadedAngle(const BsplineSurface& s, double motor_position_m,
                                   double q_lo, double q_hi) {
  return Solve([&](double q) { return s.Evaluate(motor_position_m, q); },
               [&](double q) { return s.DerivativeY(motor_position_m, q); }, q_lo, q_hi);
}

}  // namespace ankletune::ident
