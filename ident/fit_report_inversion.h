// The LUT3 inversion error on a grid, for the fit report and its figure.
//
// LUT3 is the device's inverse of LUT1 (the paper's feed-forward table,
// eq. 9: x = LUT3(q, M) with S(x, q) = M). Between its nodes the device
// interpolates (controllers::Evaluate, cubic), so the motor position it
// recovers differs from the exact root of the fitted surface S. This file
// evaluates that difference over LUT3's whole domain on a grid twice as fine
// as LUT3's nodes (every node and every midpoint between nodes, on both
// axes):
//   recovered x_r = LUT3(q, M)                (device interpolation, cubic)
//   true      x_t : S(x_t, q) = M             (Newton on S, lut_inversion.h)
//   position error  x_r - x_t                 [m]
//   moment error    S(x_r, q) - M             [N·m]
// Points whose true root lies outside the fitted motor range (LUT3 was
// extrapolated there) carry NaN and in_range = false.
#pragma once

#include <cstdint>
#include <vector>

#include "ident/lut_fit.h"

namespace ankletune::ident {

struct InversionErrorGrid {
  // Grid axes in SI: angle nodes q_i = angle_min_rad + i * angle_step_rad,
  // moment nodes M_j = moment_min_nm + j * moment_step_nm.
  double angle_min_rad = 0.0, angle_step_rad = 0.0;
  double moment_min_nm = 0.0, moment_step_nm = 0.0;
  int n_angle = 0, n_moment = 0;
  // values[i * n_moment + j]; NaN where !in_range.
  std::vector<double> recovered_motor_position_m;
  std::vector<double> true_motor_position_m;
  std::vector<double> position_err_m;
  std::vector<double> moment_err_nm;
  std::vector<uint8_t> in_range;
  double max_abs_position_err_m = 0.0;  // over the in-range points
  double max_abs_moment_err_nm = 0.0;
  int n_in_range = 0;
};

// Evaluates result.lut3 against result.surface as described above.
InversionErrorGrid EvaluateInversionError(const LutFitResult& result);

}  // namespace ankletune::ident
