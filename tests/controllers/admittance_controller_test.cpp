// Admittance controller: eq. (6) exactly for B_d = I_d = 0, the first-order
// time constant B_d/K_d, unconditional stability of the implicit update,
// and the ankle controller x_d = LUT3(q_d, M) + K (q - q_d).
#include "controllers/admittance_controller.h"

#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "controllers/parameter_block.h"
#include "controllers/sea_geometry.h"

namespace ankletune::controllers {
namespace {

constexpr double kTimeConstantTolerance = 0.02;  // +-2 % of B_d / K_d
constexpr double kSteadyStateTolerance = 1e-4;   // relative
constexpr float kNmPerDeg = kNmPerDegInNmPerRad;
constexpr double kLut2ToleranceRad = 5e-4;     // bilinear on the 32-node grid
constexpr double kRoundTripToleranceM = 2e-6;  // LUT3(LUT2(x), 0) vs x
constexpr double kOvershootTolerance = 0.02;   // absolute, on the overshoot ratio

struct Tables {
  ParameterBlock p = MakeDefaultParameterBlock();
  AdmittanceTables View() const { return AdmittanceTables{&p.lut2, &p.lut3, Interpolation::kLinear}; }
};

TEST(Admittance, ZeroDampingIsEquation6ToFloatRounding) {
  const Tables t;
  std::mt19937 rng(2024);
  std::uniform_real_distribution<float> moment(-20.0f, 120.0f), xtc(-0.008f, 0.012f),
      angle(-0.3f, 0.2f);
  for (float kd_deg : {10.0f, 15.0f, 20.0f}) {
    AdmittanceConfig c;
    c.k_d_nm_per_rad = kd_deg * kNmPerDeg;
    AdmittanceController ac;
    for (int i = 0; i < 2000; ++i) {
      const float m = moment(rng), x = xtc(rng), q = angle(rng);
      const AdmittanceOutput out = ac.Step(c, t.View(), x, m, q, 0.001f);
      const float qe = Evaluate(t.p.lut2, x).value;
      EXPECT_EQ(out.equilibrium_angle_rad, qe);
      // q_d = q_e + M / K_d, the same float operations: bitwise equal.
      EXPECT_EQ(out.desired_angle_rad, qe + m / c.k_d_nm_per_rad);
      EXPECT_EQ(out.feedforward_m, Evaluate(t.p.lut3, out.desired_angle_rad, m).value);
      EXPECT_EQ(out.feedback_m,
                c.feedback_gain_k * kFeedbackGainMPerRadPerUnit * (q - out.desired_angle_rad));
      EXPECT_EQ(out.motor_position_m, out.feedforward_m + out.feedback_m);
    }
  }
}

TEST(Admittance, EquilibriumIsTheUnloadedAngleOfTheTibiaCommand) {
  const Tables t;
  const SeaGeometry g;
  AdmittanceController ac;
  // Motor positions whose unloaded angle lies inside LUT3's angle axis
  // (-20..15 deg): x in (-r sin 15 deg, r sin 20 deg).
  for (float x = -0.0072f; x < 0.0095f; x += 0.0003f) {
    const AdmittanceOutput out = ac.Step(AdmittanceConfig{}, t.View(), x, 0.0f, 0.0f, 0.001f);
    EXPECT_NEAR(out.equilibrium_angle_rad, SeaUnloadedAngle(g, x), kLut2ToleranceRad);
    // At M = 0 the feedforward is the motor position of q_e unloaded: x.
    EXPECT_FALSE(out.lut_out_of_range);
    EXPECT_NEAR(out.feedforward_m, x, kRoundTripToleranceM);
  }
}

// Time for e = q_d - q_e to reach (1 - 1/e) of its final value after a
// moment step, linearly interpolated between samples.
double RiseTime63(const AdmittanceConfig& c, double period_s, double moment_nm) {
  const Tables t;
  AdmittanceController ac;
  const double final_e = moment_nm / static_cast<double>(c.k_d_nm_per_rad);
  const double target = (1.0 - std::exp(-1.0)) * final_e;
  double prev = 0.0;
  for (int n = 1; n < 100000; ++n) {
    const AdmittanceOutput out = ac.Step(c, t.View(), 0.0f, static_cast<float>(moment_nm), 0.0f,
                                         static_cast<float>(period_s));
    const double e = static_cast<double>(out.desired_angle_rad - out.equilibrium_angle_rad);
    if (e >= target) return period_s * (n - 1 + (target - prev) / (e - prev));
    prev = e;
  }
  return -1.0;
}

TEST(Admittance, DampingGivesFirstOrderTimeConstantBdOverKd) {
  struct Case {
    float kd_deg, bd, period_s;
  };
  for (const Case& k : {Case{15.0f, 86.0f, 0.001f}, Case{10.0f, 20.0f, 0.001f},
                        Case{20.0f, 60.0f, 0.001f}}) {
    AdmittanceConfig c;
    c.k_d_nm_per_rad = k.kd_deg * kNmPerDeg;
    c.b_d_nms_per_rad = k.bd;
    const double tau = static_cast<double>(k.bd) / static_cast<double>(c.k_d_nm_per_rad);
    // Backward Euler lags the continuous response by about h/2, i.e.
    // h / (2 tau) of tau: 0.5-1.4 % for these cases.
    const double measured = RiseTime63(c, static_cast<double>(k.period_s), 50.0);
    std::printf("K_d %.0f N m/deg, B_d %.0f N m s/rad, h %.3f s: tau %.5f s, measured %.5f s\n",
                static_cast<double>(k.kd_deg), static_cast<double>(k.bd),
                static_cast<double>(k.period_s), tau, measured);
    EXPECT_NEAR(measured, tau, kTimeConstantTolerance * tau) << "K_d " << k.kd_deg << " B_d " << k.bd;
  }
}

TEST(Admittance, ImplicitUpdateIsStableAtAnyPeriod) {
  const Tables t;
  AdmittanceConfig c;
  c.k_d_nm_per_rad = 40.0f * kNmPerDeg;
  c.b_d_nms_per_rad = 0.01f;
  c.i_d_kgm2 = 0.001f;  // explicit Euler would diverge at this h
  AdmittanceController ac;
  const float h = 0.02f;
  double peak = 0.0;
  AdmittanceOutput out{};
  for (int i = 0; i < 2000; ++i) {
    out = ac.Step(c, t.View(), 0.0f, 50.0f, 0.0f, h);
    peak = std::fmax(peak, std::fabs(static_cast<double>(out.desired_angle_rad - out.equilibrium_angle_rad)));
  }
  const double final_e = 50.0 / static_cast<double>(c.k_d_nm_per_rad);
  EXPECT_LT(peak, 2.0 * final_e);
  EXPECT_NEAR(static_cast<double>(out.desired_angle_rad - out.equilibrium_angle_rad), final_e,
              kSteadyStateTolerance * final_e * 10);
}

TEST(Admittance, InertiaAndDampingSettleWithTheSecondOrderResponse) {
  // I e'' + B e' + K e = M: underdamped; compare the first overshoot with
  // exp(-zeta pi / sqrt(1 - zeta^2)) at a fine period.
  const Tables t;
  AdmittanceConfig c;
  c.k_d_nm_per_rad = 15.0f * kNmPerDeg;
  c.i_d_kgm2 = 0.5f;
  c.b_d_nms_per_rad = 5.0f;
  const double k = static_cast<double>(c.k_d_nm_per_rad), b = 5.0, m = 0.5;
  const double zeta = b / (2.0 * std::sqrt(k * m));
  const double overshoot_ref = std::exp(-zeta * M_PI / std::sqrt(1.0 - zeta * zeta));
  AdmittanceController ac;
  const double final_e = 30.0 / k;
  double peak = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const AdmittanceOutput out = ac.Step(c, t.View(), 0.0f, 30.0f, 0.0f, 1e-4f);
    peak = std::fmax(peak, static_cast<double>(out.desired_angle_rad - out.equilibrium_angle_rad));
  }
  // Backward Euler adds numerical damping ~ omega h / 2 (~0.2 % here).
  EXPECT_NEAR(peak / final_e - 1.0, overshoot_ref, kOvershootTolerance);
}

}  // namespace
}  // namespace ankletune::controllers
