// Closed loop on the host series-elastic plant: the AC imposes its K_d as
// the ankle quasi-stiffness; the TC leaves the (softer) passive spring.
#include <cmath>
#include <cstdio>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>

#include "controllers/prosthesis_controller.h"
#include "tests/controllers/sea_plant.h"

namespace ankletune::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStridePeriodS = 1.47;      // the paper's mean stride
constexpr double kStanceFraction = 0.6;
constexpr double kPeakMomentNm = 1.2 * 59.0;  // 1.2 N m/kg x 59 kg
// Tibia swing amplitude giving L_n ~ 1.1 with the default TibiaConfig, so
// the TC command is x_g (no moment-feedback blend, eq. (2)).
constexpr double kTibiaAmplitudeRad = 0.2976;
constexpr int kStrides = 6;
constexpr double kQuasiStiffnessTolerance = 0.05;  // +-5 % of K_d

// Least-squares slope of y against x.
double Slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= static_cast<double>(x.size());
  my /= static_cast<double>(x.size());
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  return sxy / sxx;
}

// Parameters with a flat gait LUT (reference angle 0 everywhere): q_e is
// then constant through stance and the moment-angle slope is the imposed
// stiffness alone.
ParameterBlock FlatGaitParameters(double k_d_nm_per_deg,
                                  Interpolation interp = Interpolation::kLinear) {
  ParameterBlock p = MakeDefaultParameterBlock();
  p.interpolation = static_cast<uint8_t>(interp);
  for (float& v : p.gait_lut.values) v = 0.0f;
  p.admittance.k_d_nm_per_rad = static_cast<float>(k_d_nm_per_deg * 180.0 / kPi);
  SealParameterBlock(&p);
  return p;
}

struct TrialResult {
  double quasi_stiffness_nm_per_deg;
  double mean_motor_position_m;  // over the fitted samples
  double peak_moment_nm;
  double max_moment_step_nm;  // largest sample-to-sample moment change
  double max_abs_command_m;
  uint32_t faults;
  bool finite;
};

// Walks kStrides strides; in each stance the external moment follows the
// stance profile. The quasi-stiffness is the slope of spring moment vs
// ankle angle while the moment rises through 20-85 % of its peak in the
// last stride's loading phase.
TrialResult RunTrial(const ParameterBlock& params, ControllerMode mode, double control_rate_hz,
                     const host::SeaPlantConfig& plant_config = host::SeaPlantConfig{}) {
  host::SeaPlant plant{plant_config};
  plant.Reset(0.0);
  ProsthesisController ctl;
  EXPECT_EQ(ctl.Init(params, mode), ParameterFault::kNone);
  const double h = 1.0 / control_rate_hz;
  const double omega = 2.0 * kPi / kStridePeriodS;
  const int steps = static_cast<int>(kStrides * kStridePeriodS * control_rate_hz);
  const double stance_s = kStanceFraction * kStridePeriodS;
  double ripple_nm = 0.0;  // largest moment change between two samples
  double previous_m = 0.0;
  std::vector<double> angle_deg;
  std::vector<double> moment_nm;
  std::vector<double> motor_m;
  TrialResult r{0.0, 0.0, 0.0, 0.0, 0.0, 0u, true};
  double peak_seen = 0.0;
  for (int i = 0; i < steps; ++i) {
    const double t = i * h;
    const double t_stride = std::fmod(t, kStridePeriodS);
    const int stride = static_cast<int>(t / kStridePeriodS);
    // Tibia angle -A cos(w t): heel strike (tibia furthest back) at t = 0.
    const double gyro = kTibiaAmplitudeRad * omega * std::sin(omega * t);
    SensorSample s{static_cast<float>(plant.ankle_angle_rad()),
                   static_cast<float>(plant.motor_position_m()), static_cast<float>(gyro)};
    const ControlOutput out = ctl.Step(s, static_cast<float>(h));
    r.faults |= out.faults;
    r.finite = r.finite && std::isfinite(out.motor_position_command_m);
    r.max_abs_command_m = std::fmax(r.max_abs_command_m, std::fabs(out.motor_position_command_m));
    const double m_ext = host::StanceMomentProfile(t_stride, stance_s, kPeakMomentNm);
    plant.Advance(h, out.motor_position_command_m, m_ext);
    if (i > 0) ripple_nm = std::fmax(ripple_nm, std::fabs(plant.spring_moment_nm() - previous_m));
    previous_m = plant.spring_moment_nm();
    if (stride == kStrides - 1 && t_stride < 0.75 * stance_s) {
      const double m = plant.spring_moment_nm();
      peak_seen = std::fmax(peak_seen, m);
      angle_deg.push_back(plant.ankle_angle_rad() * 180.0 / kPi);
      moment_nm.push_back(m);
      motor_m.push_back(plant.motor_position_m());
    }
  }
  std::vector<double> a, m;
  double motor_sum = 0.0;
  for (size_t i = 0; i < angle_deg.size(); ++i) {
    if (moment_nm[i] >= 0.2 * peak_seen && moment_nm[i] <= 0.85 * peak_seen) {
      a.push_back(angle_deg[i]);
      m.push_back(moment_nm[i]);
      motor_sum += motor_m[i];
    }
  }
  r.mean_motor_position_m = motor_sum / static_cast<double>(a.size());
  r.max_moment_step_nm = ripple_nm;
  r.peak_moment_nm = peak_seen;
  EXPECT_GT(a.size(), 50u);
  r.quasi_stiffness_nm_per_deg = Slope(a, m);
  return r;
}

// (K_d in N m/deg, controller rate in Hz)
class AdmittanceQuasiStiffness
    : public ::testing::TestWithParam<std::tuple<double, double>> {};

TEST_P(AdmittanceQuasiStiffness, MatchesDesiredStiffness) {
  const double k_d = std::get<0>(GetParam());
  const double rate_hz = std::get<1>(GetParam());
  const TrialResult r = RunTrial(FlatGaitParameters(k_d), ControllerMode::kAdmittance, rate_hz);
  std::printf("AC K_d = %.1f N m/deg at %.0f Hz: quasi-stiffness %.3f N m/deg\n", k_d, rate_hz,
              r.quasi_stiffness_nm_per_deg);
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_NEAR(r.quasi_stiffness_nm_per_deg, k_d, kQuasiStiffnessTolerance * k_d);
}

TEST(AdmittanceQuasiStiffnessCubic, MatchesDesiredStiffnessWithBicubicTables) {
  const TrialResult r = RunTrial(FlatGaitParameters(15.0, Interpolation::kCubic),
                                 ControllerMode::kAdmittance, 1000.0);
  std::printf("AC K_d = 15.0 N m/deg, bicubic tables: quasi-stiffness %.3f N m/deg\n",
              r.quasi_stiffness_nm_per_deg);
  EXPECT_EQ(r.faults, 0u);
  EXPECT_NEAR(r.quasi_stiffness_nm_per_deg, 15.0, kQuasiStiffnessTolerance * 15.0);
}

TEST(AdmittanceDamping, DampingBdStabilisesALightlyDampedLoad) {
  // With little damping in the load (2 N m s/rad) the B_d = 0 loop at
  // K_d = 20 N m/deg oscillates (sea_plant.h); a small imposed damping B_d
  // restores a smooth stance with the desired quasi-stiffness.
  host::SeaPlantConfig light;
  light.joint_damping_nms_per_rad = 2.0;
  ParameterBlock undamped = FlatGaitParameters(20.0);
  ParameterBlock damped = FlatGaitParameters(20.0);
  damped.admittance.b_d_nms_per_rad = 3.0f;
  SealParameterBlock(&damped);
  const TrialResult u = RunTrial(undamped, ControllerMode::kAdmittance, 1000.0, light);
  const TrialResult d = RunTrial(damped, ControllerMode::kAdmittance, 1000.0, light);
  std::printf("light load, K_d 20: B_d 0 -> max moment step %.2f N m, faults %u; "
              "B_d 3 -> %.2f N m, quasi-stiffness %.3f N m/deg\n",
              u.max_moment_step_nm, u.faults, d.max_moment_step_nm, d.quasi_stiffness_nm_per_deg);
  // The load profile itself changes by at most ~0.5 N m per 1 ms sample
  // (its fall: 70.8 N m x pi/2 over 0.22 s); twice that is still smooth.
  constexpr double kSmoothMomentStepNm = 1.0;
  EXPECT_TRUE(u.faults != 0u || u.max_moment_step_nm > kSmoothMomentStepNm);
  EXPECT_EQ(d.faults, 0u);
  EXPECT_LT(d.max_moment_step_nm, kSmoothMomentStepNm);
  EXPECT_NEAR(d.quasi_stiffness_nm_per_deg, 20.0, kQuasiStiffnessTolerance * 20.0);
}

INSTANTIATE_TEST_SUITE_P(PaperStiffnesses, AdmittanceQuasiStiffness,
                         ::testing::Combine(::testing::Values(10.0, 15.0, 20.0),
                                            ::testing::Values(500.0, 1000.0)));

TEST(TibiaQuasiStiffness, ClearlyBelowAdmittance) {
  const TrialResult r = RunTrial(FlatGaitParameters(15.0), ControllerMode::kTibia, 1000.0);
  std::printf("TC quasi-stiffness %.3f N m/deg\n", r.quasi_stiffness_nm_per_deg);
  EXPECT_TRUE(r.finite);
  EXPECT_EQ(r.faults, 0u);
  // The TC holds x_g, so the ankle shows the passive spring: the reference
  // is the slope of the closed form M = k (x + r sin q) r cos q at the
  // trial's motor position over the same 20-85 % moment range, computed
  // here by bisection for q(M) and a least-squares fit.
  const SeaGeometry g;
  const double k = static_cast<double>(g.spring_stiffness_n_per_m);
  const double rr = static_cast<double>(g.lever_arm_m);
  const double x = r.mean_motor_position_m;
  std::vector<double> qs, ms;
  for (int i = 0; i <= 100; ++i) {
    const double target = r.peak_moment_nm * (0.2 + 0.65 * i / 100.0);
    double lo = -0.5, hi = 0.6;
    for (int it = 0; it < 100; ++it) {
      const double mid = 0.5 * (lo + hi);
      ((k * (x + rr * std::sin(mid)) * rr * std::cos(mid)) < target ? lo : hi) = mid;
    }
    qs.push_back(0.5 * (lo + hi) * 180.0 / kPi);
    ms.push_back(target);
  }
  const double passive_nm_per_deg = Slope(qs, ms);
  std::printf("passive spring slope at x = %.3f mm: %.3f N m/deg\n", x * 1e3, passive_nm_per_deg);
  EXPECT_NEAR(r.quasi_stiffness_nm_per_deg, passive_nm_per_deg,
              kQuasiStiffnessTolerance * passive_nm_per_deg);
  EXPECT_LT(r.quasi_stiffness_nm_per_deg, 0.6 * 10.0);  // well below the softest AC
}

}  // namespace
}  // namespace ankletune::controllers
