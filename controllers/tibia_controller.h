// Tibia controller (TC) of the paper's Methods, "Tibia Controller",
// eqs. (1)-(4), with the phase-plane gait percent of Holgate, Sugar and
// Bohler, "A novel control algorithm for wearable robotics using phase plane
// invariants", ICRA 2009 (the paper's reference holgate2009novel).
//
// Per step, from the tibia gyro w (rad/s) and the measured moment M:
//   1. Drift removal, all with time constant gyro_drift_time_constant_s:
//      the gyro bias is the low-pass of w (a walking tibia's mean rate is
//      zero) and is subtracted; the tibia angle th is the leaky integral of
//      the de-biased rate minus its own low-pass (a band-pass around the
//      stride frequency, so no bias integrates into a ramp).
//   2. Phase plane: u = th / A_th, v = w / A_w with A the running amplitudes
//      (A^2 = low-pass of 2 x^2, i.e. the amplitude of a sinusoid of that
//      RMS, time constant amplitude_time_constant_s). The phase angle
//      phi = atan2(v, -u) - phase_offset_rad grows through the stride; heel
//      strike (tibia furthest back, w = 0) is phi = 0. gait percent =
//      100 phi / (2 pi), in [0, 100).
//   3. Stride length L_s = 4 leg_length_m sin(A_th) (a leg swinging +-A_th
//      takes a step of 2 l sin A_th; a stride is two steps) and
//      L_n = L_s / ssp_stride_length_m (eq. (4)). The shank swings further
//      than the whole leg, so L_s is a proxy (on the Moore et al. 2015
//      treadmill data it reads 1.6 m for a 1.07 m stride): set
//      ssp_stride_length_m to this estimator's L_s at the user's
//      self-selected pace so that the scale cancels in L_n.
//   4. Reference angle q_g = gait LUT(gait percent, L_n), motor reference
//      x_g = LUT3(q_g, 0) (the prosthesis kinematics at zero load).
//   5. Moment feedback x_m = x_g + moment_feedback_gain_m_per_nm * M.
//   6. Blend (eqs. (2), (3)): x_d^tc = a x_m + (1 - a) x_g with
//      a = 0.5 cos(pi L_n) + 0.5 for L_n < 1, x_d^tc = x_g otherwise.
// Below min_angle_amplitude_rad or min_rate_amplitude_rad_per_s there is no
// stride: the gait percent holds and L_n = 0. |w| below
// standstill_gyro_rad_per_s for standstill_time_s is standstill.
// atan2, sin and cos come from controllers/portable_math.h, so a step gives
// the same bits on the host and on the device.
#ifndef ANKLETUNE_CONTROLLERS_TIBIA_CONTROLLER_H_
#define ANKLETUNE_CONTROLLERS_TIBIA_CONTROLLER_H_

#include <cstdint>

#include "controllers/lut.h"

namespace ankletune::controllers {

struct TibiaConfig {
  float gyro_drift_time_constant_s = 2.0f;
  float amplitude_time_constant_s = 1.5f;
  float phase_offset_rad = 0.0f;
  float leg_length_m = 0.90f;
  float ssp_stride_length_m = 0.96f;  // 0.65 m/s x 1.47 s in the paper
  float moment_feedback_gain_m_per_nm = 1.0e-5f;
  float min_angle_amplitude_rad = 0.05f;
  float min_rate_amplitude_rad_per_s = 0.3f;
  float standstill_gyro_rad_per_s = 0.15f;
  float standstill_time_s = 0.5f;
  float swing_start_percent = 62.0f;  // swing phase: a safe instant
  float swing_end_percent = 95.0f;
};

// Gait LUT grid of the default table (x = gait percent, y = L_n).
inline constexpr float kGaitLutPercentMax = 100.0f;
inline constexpr float kGaitLutStrideMax = 1.5f;

// True when every field is finite and in its documented range.
bool IsValidTibiaConfig(const TibiaConfig& config);

// A healthy-like reference ankle angle (rad) over gait percent x normalised
// stride length: heel-strike plantarflexion, stance dorsiflexion, push-off
// plantarflexion, swing return; the excursions scale with L_n.
void FillDefaultGaitLut(Lut2d* gait_lut);

struct TibiaTables {
  const Lut2d* gait_lut;  // reference angle = f(gait percent, L_n)
  const Lut2d* lut3;      // motor position = f(angle, moment)
  Interpolation interpolation;
};

struct TibiaOutput {
  float motor_position_m;     // x_d^tc
  float reference_motor_m;    // x_g
  float moment_command_m;     // x_m
  float reference_angle_rad;  // q_g
  float gait_percent;
  float normalised_stride_length;  // L_n
  float blend_a;                   // a of eq. (3)
  bool lut_out_of_range;
};

struct TibiaState {
  float integrated_angle_rad = 0.0f;  // leaky integral of the de-biased gyro
  float drift_rad = 0.0f;             // its low-pass (removed)
  float tibia_angle_rad = 0.0f;
  float angle_power = 0.0f;           // low-pass of 2 th^2
  float rate_power = 0.0f;            // low-pass of 2 w^2
  float gait_percent = 0.0f;
  float stride_length_m = 0.0f;
  float normalised_stride_length = 0.0f;
  float still_time_s = 0.0f;
  uint8_t standstill = 0;
  uint8_t in_swing = 0;
  uint8_t stride_valid = 0;
  uint8_t reserved = 0;
  float gyro_bias_rad_per_s = 0.0f;   // low-pass of the gyro (removed)
};

class TibiaController {
 public:
  void Reset() { state_ = TibiaState{}; }

  // No heap, no exceptions. Config assumed validated.
  TibiaOutput Step(const TibiaConfig& config, const TibiaTables& tables,
                   float tibia_gyro_rad_per_s, float moment_nm, float period_s);

  const TibiaState& state() const { return state_; }

 private:
  TibiaState state_;
};

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_TIBIA_CONTROLLER_H_
