// Admittance controller (AC) of the paper's Methods, "Admittance Controller",
// eqs. (5)-(11). It imposes on the ankle the spring-damper-inertia behaviour
//     M = K_d (q_d - q_e) + B_d (dq_d - dq_e) + I_d (ddq_d - ddq_e)    (5)
// around the equilibrium angle q_e = LUT2(x_d^tc) (the unloaded angle of the
// tibia controller's command, eq. (7)), and turns the desired angle into a
// motor command through the ankle controller:
//     x_FF = LUT3(q_d, M)                                              (8)
//     x_FB = K (q - q_d)          (see the sign note below)            (9)
//     x_d  = x_FF + x_FB                                               (10)
// M is the moment measured through the series spring, M = LUT1(x, q).
//
// Discretisation. With e = q_d - q_e, eq. (5) is I_d e'' + B_d e' + K_d e = M.
// For B_d = I_d = 0 the paper's law q_d = q_e + M / K_d (eq. (6)) is used
// verbatim. Otherwise it is integrated with backward (implicit) Euler at the
// step period h, which is unconditionally stable and never rings:
//     v_n = (M_n - K_d e_{n-1} + (I_d / h) v_{n-1}) / (I_d / h + B_d + K_d h)
//     e_n = e_{n-1} + h v_n
// For I_d = 0 the step response of q_d is first order with time constant
// B_d / K_d (discretely h / ln(1 + h K_d / B_d), within h/(2 tau) of it).
//
// Sign note on eq. (9). Here q is dorsiflexion-positive and a motor advance
// raises the plantarflexion moment (dM/dx > 0, see sea_geometry.h), so with
// the foot loaded a motor advance plantarflexes the ankle. Negative feedback
// therefore advances the motor when the ankle is more dorsiflexed than
// desired: x_FB = K (q - q_d). The paper writes K (q_d - q) for a motor
// coordinate of the opposite sense; the gain is the same.
//
// Units: k_d_nm_per_rad (N m/rad), b_d_nms_per_rad (N m s/rad), i_d_kgm2
// (kg m^2). feedback_gain_k is in the paper's device unit, millimetres of
// motor travel per degree of angle error (K = 0.45), converted here by
// kFeedbackGainMPerRadPerUnit.
#ifndef ANKLETUNE_CONTROLLERS_ADMITTANCE_CONTROLLER_H_
#define ANKLETUNE_CONTROLLERS_ADMITTANCE_CONTROLLER_H_

#include <cstdint>

#include "controllers/lut.h"

namespace ankletune::controllers {

// 1 mm/deg expressed in m/rad: 1e-3 * 180 / pi.
inline constexpr float kFeedbackGainMPerRadPerUnit = 0.057295780f;
// 1 N m/deg in N m/rad.
inline constexpr float kNmPerDegInNmPerRad = 57.295780f;

struct AdmittanceConfig {
  float k_d_nm_per_rad = 15.0f * kNmPerDegInNmPerRad;  // K_d, 15 N m/deg
  float feedback_gain_k = 0.45f;                        // K, mm/deg
  float b_d_nms_per_rad = 0.0f;                          // B_d
  float i_d_kgm2 = 0.0f;                                 // I_d
};

// The tables the AC reads (owned by the parameter block).
struct AdmittanceTables {
  const Lut1d* lut2;  // unloaded angle q_u = f(x)
  const Lut2d* lut3;  // motor position x = f(q, M)
  Interpolation interpolation;
};

struct AdmittanceOutput {
  float equilibrium_angle_rad;   // q_e
  float desired_angle_rad;       // q_d
  float feedforward_m;           // x_FF
  float feedback_m;              // x_FB
  float motor_position_m;        // x_d = x_FF + x_FB
  bool lut_out_of_range;
};

// Fixed-size, plain; logged as is.
struct AdmittanceState {
  float offset_rad = 0.0f;            // e = q_d - q_e
  float offset_rate_rad_per_s = 0.0f; // de/dt
  float equilibrium_angle_rad = 0.0f;
  float desired_angle_rad = 0.0f;
  uint32_t steps = 0;
};

class AdmittanceController {
 public:
  // Back to rest: e = 0, e' = 0.
  void Reset() { state_ = AdmittanceState{}; }

  // x_d_tc: the tibia controller's command (m); moment_nm: LUT1(x, q);
  // ankle_angle_rad: measured q. Config values are assumed validated
  // (ValidateParameterBlock); no heap, no exceptions.
  AdmittanceOutput Step(const AdmittanceConfig& config, const AdmittanceTables& tables,
                        float x_d_tc_m, float moment_nm, float ankle_angle_rad,
                        float period_s);

  const AdmittanceState& state() const { return state_; }

 private:
  AdmittanceState state_;
};

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_ADMITTANCE_CONTROLLER_H_
