// The series-elastic ankle geometry of an ROA-like prosthesis as closed-form
// pure functions. This is the one definition of the mechanism: the host plant
// of the controller tests, ident/'s synthetic calibration sweeps and the
// MuJoCo simulation all use it, and FillLutsFromGeometry() builds the default
// LUT1/LUT2/LUT3 of the paper (Methods, eq. (1) and the LUT2/LUT3 of the
// admittance controller) from it.
//
// Mechanism: the ball-screw nut (motor position x, m) drives one end of a
// linear spring of stiffness k (377 kN/m on the ROA); the other end sits on a
// lever of radius r fixed to the foot, so an ankle rotation q (dorsiflexion
// positive) moves it by r sin q and the spring acts on the lever with moment
// arm r cos q:
//     compression  d = x - x0 + r sin q
//     moment       M = k d r cos q              (plantarflexion positive)
// Hence dM/dx = k r cos q > 0 (more travel, more moment) and, near q = 0,
// dM/dq = k r (r cos^2 q - d sin q) > 0 (passive stiffness). Inverses:
//     unloaded angle  q_u(x)  = asin((x0 - x) / r)
//     motor position  x(q, M) = x0 + M / (k r cos q) - r sin q
// With r = 28 mm the passive stiffness k r^2 is about 5.2 N m/deg (the
// paper's TC quasi-stiffness is about 5 N m/deg) and a 70 N m stance peak
// (1.2 N m/kg x 59 kg) takes about 6.6 mm of spring compression.
#ifndef ANKLETUNE_CONTROLLERS_SEA_GEOMETRY_H_
#define ANKLETUNE_CONTROLLERS_SEA_GEOMETRY_H_

#include "controllers/lut.h"

namespace ankletune::controllers {

struct SeaGeometry {
  float spring_stiffness_n_per_m = 377000.0f;
  float lever_arm_m = 0.028f;
  // Motor position at which the spring is relaxed with the ankle at q = 0.
  float motor_offset_m = 0.0f;
  // Ranges the default tables span (the device's travel and joint range).
  float motor_position_min_m = -0.012f;
  float motor_position_max_m = 0.020f;
  float ankle_angle_min_rad = -0.34906585f;  // -20 deg
  float ankle_angle_max_rad = 0.26179939f;   // +15 deg
  float moment_min_nm = -30.0f;
  float moment_max_nm = 130.0f;

  // True when every field is finite, k and r are positive, the ranges are
  // ordered, |angle| < 80 deg and the motor range keeps |x - x0| < r (so the
  // unloaded angle exists everywhere on it).
  bool IsValid() const;
};

// M = k (x - x0 + r sin q) r cos q.
float SeaAnkleMoment(const SeaGeometry& g, float motor_position_m, float ankle_angle_rad);
// Spring compression d = x - x0 + r sin q (m).
float SeaSpringCompression(const SeaGeometry& g, float motor_position_m,
                           float ankle_angle_rad);
// dM/dq at fixed motor position (the passive stiffness, N m/rad).
float SeaPassiveStiffness(const SeaGeometry& g, float motor_position_m,
                          float ankle_angle_rad);
// q with M(x, q) = 0: asin((x0 - x) / r), argument clamped to [-1, 1].
float SeaUnloadedAngle(const SeaGeometry& g, float motor_position_m);
// x with M(x, q) = moment: x0 + M / (k r cos q) - r sin q.
float SeaMotorPositionFor(const SeaGeometry& g, float ankle_angle_rad, float moment_nm);

// Default tables on kLutMaxNodes-node grids over the geometry's ranges:
// lut1 over (motor position, angle), lut2 over motor position, lut3 over
// (angle, moment). Any pointer may be null to skip that table.
void FillLutsFromGeometry(const SeaGeometry& g, Lut2d* lut1, Lut1d* lut2, Lut2d* lut3);

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_SEA_GEOMETRY_H_
