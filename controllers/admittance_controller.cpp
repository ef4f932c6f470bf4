// Admittance controller and ankle controller (see admittance_controller.h).
#include "controllers/admittance_controller.h"

namespace ankletune::controllers {

AdmittanceOutput AdmittanceController::Step(const AdmittanceConfig& c,
                                            const AdmittanceTables& tables, float x_d_tc_m,
                                            float moment_nm, float ankle_angle_rad,
                                            float period_s) {
  AdmittanceState& s = state_;
  AdmittanceOutput out{};
  const LutResult qe = Evaluate(*tables.lut2, x_d_tc_m, tables.interpolation);
  out.equilibrium_angle_rad = qe.value;

  const float k = c.k_d_nm_per_rad;
  if (c.b_d_nms_per_rad == 0.0f && c.i_d_kgm2 == 0.0f) {
    // Eq. (6) verbatim: q_d = q_e + M / K_d.
    const float e = moment_nm / k;
    s.offset_rate_rad_per_s = s.steps > 0 ? (e - s.offset_rad) / period_s : 0.0f;
    s.offset_rad = e;
  } else {
    // Backward Euler of I e'' + B e' + K e = M (header).
    const float h = period_s;
    const float inertia_per_h = c.i_d_kgm2 / h;
    const float v = (moment_nm - k * s.offset_rad + inertia_per_h * s.offset_rate_rad_per_s) /
                    (inertia_per_h + c.b_d_nms_per_rad + k * h);
    s.offset_rate_rad_per_s = v;
    s.offset_rad += h * v;
  }
  const float qd = qe.value + s.offset_rad;
  s.equilibrium_angle_rad = qe.value;
  s.desired_angle_rad = qd;
  ++s.steps;

  out.desired_angle_rad = qd;
  const LutResult ff = Evaluate(*tables.lut3, qd, moment_nm, tables.interpolation);
  out.feedforward_m = ff.value;
  // x_FB = K (q - q_d): see the sign note in the header.
  out.feedback_m = c.feedback_gain_k * kFeedbackGainMPerRadPerUnit * (ankle_angle_rad - qd);
  out.motor_position_m = out.feedforward_m + out.feedback_m;
  out.lut_out_of_range = qe.out_of_range || ff.out_of_range;
  return out;
}

}  // namespace ankletune::controllers
