// LUT3 inversion error on a grid (see fit_report_inversion.h).
#include "ident/fit_report_inversion.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "controllers/lut.h"
#include "ident/lut_inversion.h"

namespace ankletune::ident {
namespace {

// Residual above which a root is not trusted as the true position.
constexpr double kRootCheck_nm = 1e-6;

// The root of S(x, q) = M in the motor range, NaN when there is none. A root
// exactly on the range's edge is taken as is: the bracketing solve moves
// away from an end whose residual is exactly zero. Every root is checked
// against S before it is used as the reference.
double TrueMotorPosition(const BsplineSurface& s, double q, double m) {
  for (double edge : {s.x_min(), s.x_max()})
    if (std::abs(s.Evaluate(edge, q) - m) <= kInversionTolerance_nm) return edge;
  const InversionResult r = SolveMotorPosition(s, q, m, s.x_min(), s.x_max());
  if (!r.converged || r.extrapolated || !(std::abs(s.Evaluate(r.value, q) - m) <= kRootCheck_nm))
    return std::numeric_limits<double>::quiet_NaN();
  return r.value;
}

}  // namespace

InversionErrorGrid EvaluateInversionError(const LutFitResult& result) {
  const controllers::Lut2d& t = result.lut3;
  const BsplineSurface& s = result.surface;
  InversionErrorGrid g;
  if (t.x.count < 2 || t.y.count < 2 || s.num_control_points() == 0) return g;
  // Nodes and midpoints: the interpolation error peaks between nodes.
  g.n_angle = 2 * t.x.count - 1;
  g.n_moment = 2 * t.y.count - 1;
  g.angle_min_rad = t.x.min;
  g.angle_step_rad = 0.5 * static_cast<double>(t.x.step);
  g.moment_min_nm = t.y.min;
  g.moment_step_nm = 0.5 * static_cast<double>(t.y.step);
  const size_t n = static_cast<size_t>(g.n_angle) * g.n_moment;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  g.recovered_motor_position_m.assign(n, nan);
  g.true_motor_position_m.assign(n, nan);
  g.position_err_m.assign(n, nan);
  g.moment_err_nm.assign(n, nan);
  g.in_range.assign(n, 0);
  for (int i = 0; i < g.n_angle; ++i) {
    for (int j = 0; j < g.n_moment; ++j) {
      // The device sees float inputs: evaluate S at the same rounded point.
      const float qf = static_cast<float>(g.angle_min_rad + i * g.angle_step_rad);
      const float mf = static_cast<float>(g.moment_min_nm + j * g.moment_step_nm);
      const double q = qf, m = mf;
      const size_t k = static_cast<size_t>(i) * g.n_moment + j;
      const controllers::LutResult rec = controllers::Evaluate(t, qf, mf, controllers::Interpolation::kCubic);
      const double x_r = rec.value;
      g.recovered_motor_position_m[k] = x_r;
      const double x_t = TrueMotorPosition(s, q, m);
      if (!std::isfinite(x_t)) continue;
      g.in_range[k] = 1;
      ++g.n_in_range;
      g.true_motor_position_m[k] = x_t;
      g.position_err_m[k] = x_r - x_t;
      g.moment_err_nm[k] = s.Evaluate(x_r, q) - m;
      g.max_abs_position_err_m = std::max(g.max_abs_position_err_m, std::abs(g.position_err_m[k]));
      g.max_abs_moment_err_nm = std::max(g.max_abs_moment_err_nm, std::abs(g.moment_err_nm[k]));
    }
  }
  return g;
}

}  // namespace ankletune::ident
