// Tibia controller on synthetic tibia kinematics with known phase, stride
// amplitude and gyro bias; eqs. (2)-(4) checked on every step.
#include "controllers/tibia_controller.h"

#include <cmath>

#include <gtest/gtest.h>

#include "controllers/parameter_block.h"
#include "controllers/sea_geometry.h"

namespace ankletune::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStridePeriodS = 1.47;
constexpr float kPeriodS = 0.001f;
// Gait percent error allowed against the true phase (percent of a stride):
// the drift high-pass leads by 2 atan(1 / (w tau)) (~1.3 % at tau = 20 s)
// and the amplitude estimate ripples at twice the stride frequency.
constexpr double kGaitPercentTolerance = 3.0;
constexpr double kStrideLengthTolerance = 0.06;  // relative
constexpr float kBlendTolerance = 1e-6f;

// Wrapped difference of two gait percents, in (-50, 50].
double PercentError(double a, double b) {
  double d = std::fmod(a - b, 100.0);
  if (d > 50.0) d -= 100.0;
  if (d <= -50.0) d += 100.0;
  return d;
}

struct Walk {
  double amplitude_rad;
  double bias_rad_per_s;
  double Gyro(double t) const {
    const double w = 2.0 * kPi / kStridePeriodS;
    return amplitude_rad * w * std::sin(w * t) + bias_rad_per_s;
  }
  double TruePercent(double t) const {
    return 100.0 * std::fmod(t, kStridePeriodS) / kStridePeriodS;
  }
};

TEST(Tibia, GaitPercentFollowsThePhasePlane) {
  const ParameterBlock p = MakeDefaultParameterBlock();
  TibiaConfig c = p.tibia;
  c.gyro_drift_time_constant_s = 20.0f;
  c.amplitude_time_constant_s = 3.0f;
  const TibiaTables tables{&p.gait_lut, &p.lut3, Interpolation::kLinear};
  TibiaController tc;
  const Walk walk{0.30, 0.0};
  double worst = 0.0;
  double stride_sum = 0.0;
  int n_checked = 0;
  for (int i = 0; i < 60000; ++i) {
    const double t = (i + 1) * static_cast<double>(kPeriodS);
    const TibiaOutput out = tc.Step(c, tables, static_cast<float>(walk.Gyro(t)), 0.0f, kPeriodS);
    if (t > 40.0) {
      worst = std::fmax(worst, std::fabs(PercentError(out.gait_percent, walk.TruePercent(t))));
      stride_sum += static_cast<double>(tc.state().stride_length_m);
      ++n_checked;
    }
  }
  EXPECT_LT(worst, kGaitPercentTolerance);
  const double true_stride = 4.0 * static_cast<double>(c.leg_length_m) * std::sin(walk.amplitude_rad);
  EXPECT_NEAR(stride_sum / n_checked, true_stride, kStrideLengthTolerance * true_stride);
}

TEST(Tibia, GyroBiasIsRemoved) {
  // A 0.05 rad/s bias would integrate to 3 rad in a minute; the drift
  // removal keeps the tibia angle bounded and centred, so the phase holds.
  const ParameterBlock p = MakeDefaultParameterBlock();
  TibiaConfig c = p.tibia;
  c.gyro_drift_time_constant_s = 5.0f;  // converges within the run
  c.amplitude_time_constant_s = 3.0f;
  const TibiaTables tables{&p.gait_lut, &p.lut3, Interpolation::kLinear};
  TibiaController tc;
  const Walk walk{0.30, 0.05};
  double worst = 0.0, max_angle = 0.0;
  for (int i = 0; i < 100000; ++i) {
    const double t = (i + 1) * static_cast<double>(kPeriodS);
    const TibiaOutput out = tc.Step(c, tables, static_cast<float>(walk.Gyro(t)), 0.0f, kPeriodS);
    if (t > 60.0) {
      worst = std::fmax(worst, std::fabs(PercentError(out.gait_percent, walk.TruePercent(t))));
      max_angle = std::fmax(max_angle, std::fabs(static_cast<double>(tc.state().tibia_angle_rad)));
    }
  }
  EXPECT_LT(max_angle, 1.2 * walk.amplitude_rad);
  EXPECT_LT(worst, kGaitPercentTolerance);
}

TEST(Tibia, BlendFollowsEquations2To4) {
  // Ramp the stride amplitude up from standing so L_n sweeps (0, >1).
  const ParameterBlock p = MakeDefaultParameterBlock();
  const TibiaConfig c = p.tibia;
  const TibiaTables tables{&p.gait_lut, &p.lut3, Interpolation::kLinear};
  const SeaGeometry g;
  TibiaController tc;
  bool saw_blend = false, saw_full = false;
  for (int i = 0; i < 30000; ++i) {
    const double t = (i + 1) * static_cast<double>(kPeriodS);
    const double amplitude = 0.35 * std::fmin(1.0, t / 20.0);
    const double w = 2.0 * kPi / kStridePeriodS;
    const float gyro = static_cast<float>(amplitude * w * std::sin(w * t));
    const float moment = static_cast<float>(40.0 * std::fmax(0.0, std::sin(w * t)));
    const TibiaOutput out = tc.Step(c, tables, gyro, moment, kPeriodS);
    const float ln = out.normalised_stride_length;
    ASSERT_EQ(ln, tc.state().stride_length_m / c.ssp_stride_length_m);
    // x_g is the unloaded kinematics of the reference angle, x_m adds the
    // moment feedback.
    EXPECT_NEAR(out.reference_motor_m, SeaMotorPositionFor(g, out.reference_angle_rad, 0.0f), 2e-6);
    EXPECT_EQ(out.moment_command_m,
              out.reference_motor_m + c.moment_feedback_gain_m_per_nm * moment);
    if (ln < 1.0f) {
      const float a = 0.5f * std::cos(3.14159265358979f * ln) + 0.5f;
      EXPECT_NEAR(out.blend_a, a, kBlendTolerance);
      EXPECT_NEAR(out.motor_position_m,
                  a * out.moment_command_m + (1.0f - a) * out.reference_motor_m, 1e-9f);
      saw_blend = saw_blend || (a > 0.05f && a < 0.95f);
    } else {
      EXPECT_EQ(out.blend_a, 0.0f);
      EXPECT_EQ(out.motor_position_m, out.reference_motor_m);
      saw_full = true;
    }
  }
  EXPECT_TRUE(saw_blend);
  EXPECT_TRUE(saw_full);
}

TEST(Tibia, StandstillAndSwingAreDetected) {
  const ParameterBlock p = MakeDefaultParameterBlock();
  const TibiaConfig c = p.tibia;
  const TibiaTables tables{&p.gait_lut, &p.lut3, Interpolation::kLinear};
  TibiaController tc;
  // Standing still: no stride, standstill after standstill_time_s.
  for (int i = 0; i < 400; ++i) tc.Step(c, tables, 0.01f, 0.0f, kPeriodS);
  EXPECT_FALSE(tc.state().standstill);
  for (int i = 0; i < 200; ++i) tc.Step(c, tables, 0.01f, 0.0f, kPeriodS);
  EXPECT_TRUE(tc.state().standstill);
  EXPECT_FALSE(tc.state().stride_valid);
  EXPECT_EQ(tc.state().normalised_stride_length, 0.0f);
  // Walking: in_swing exactly when the gait percent is in the swing window.
  const Walk walk{0.30, 0.0};
  int swing_steps = 0;
  for (int i = 0; i < 20000; ++i) {
    const double t = (i + 1) * static_cast<double>(kPeriodS);
    const TibiaOutput out = tc.Step(c, tables, static_cast<float>(walk.Gyro(t)), 0.0f, kPeriodS);
    if (t < 10.0) continue;
    EXPECT_FALSE(tc.state().standstill);
    const bool expect_swing = out.gait_percent >= c.swing_start_percent &&
                              out.gait_percent < c.swing_end_percent;
    EXPECT_EQ(tc.state().in_swing != 0, expect_swing);
    swing_steps += tc.state().in_swing;
  }
  // (95 - 62) % of the ~10 s checked.
  EXPECT_NEAR(swing_steps, 0.33 * 10000, 0.05 * 10000);
}

}  // namespace
}  // namespace ankletune::controllers
