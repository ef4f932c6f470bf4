// Closed-form inverse kinematics of one walker leg (hip abduction, hip
// flexion, knee), used to turn a desired swing-ankle position into joint
// targets.
//
// The hip chain is R = R_add(a) R_x(f) from the pelvis (walker_model.h), the
// knee flexes the shank backwards about the thigh's -x axis and the hip
// rotation is held at zero. For an ankle at p (pelvis frame, relative to the
// hip centre, z up, y forward, x right):
//   a = atan2(side * p_x, -p_z)                       side = -1 left, +1 right
//   D = |p|,  cos k = (D^2 - l1^2 - l2^2) / (2 l1 l2)  (law of cosines)
//   f = atan2(p_y, sqrt(p_x^2 + p_z^2)) + atan2(l2 sin k, l1 + l2 cos k)
// A target beyond reach is pulled in to 99.9 % of the leg length.
#pragma once

namespace ankletune::sim {

struct LegAngles {
  double hip_add_rad = 0.0;
  double hip_flex_rad = 0.0;
  double knee_rad = 0.0;
};

LegAngles SolveLegIk(const double ankle_in_pelvis_m[3], double thigh_length_m,
                     double shank_length_m, int side);

}  // namespace ankletune::sim
