#include "tuning/logged_surrogate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "datasets/units.h"

namespace ankletune::tuning {
namespace {

// y(z) = 2 + 3 z − 4 z², sampled with noise at five settings.
TEST(MetricSurrogateTest, RecoversAKnownQuadraticWithHonestUncertainty) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  auto truth = [](double z) { return 2 + 3 * z - 4 * z * z; };
  std::vector<std::vector<double>> zs, samples;
  for (double z : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    zs.push_back({z});
    std::vector<double> s;
    for (int k = 0; k < 25; ++k) s.push_back(truth(z) + noise(rng));
    samples.push_back(s);
  }
  MetricSurrogate m;
  m.Fit(zs, samples);
  EXPECT_EQ(m.degree(), 2);
  int covered = 0, total = 0;
  for (double z = 0.0; z <= 1.0001; z += 0.05) {
    const double sd = m.Sd({z});
    EXPECT_GT(sd, 0.0);
    EXPECT_LT(sd, 0.2);
    covered += std::abs(m.Mean({z}) - truth(z)) <= 3 * sd;
    ++total;
  }
  EXPECT_GE(covered, total - 1);
  // The analytic gradient matches the slope of the fitted mean.
  const double h = 1e-6;
  EXPECT_NEAR(m.Gradient({0.4})[0], (m.Mean({0.4 + h}) - m.Mean({0.4 - h})) / (2 * h), 1e-5);
}

TEST(MetricSurrogateTest, DegreeFollowsTheNumberOfDistinctSettings) {
  MetricSurrogate m;
  m.Fit({{0.0}, {1.0}}, {{1.0, 1.1}, {3.0, 2.9}});
  EXPECT_EQ(m.degree(), 1);
  EXPECT_NEAR(m.Mean({0.5}), 2.0, 1e-6);
  MetricSurrogate c;
  c.Fit({{0.3}}, {{5.0, 5.2}});
  EXPECT_EQ(c.degree(), 0);
  EXPECT_THROW(c.Fit({{0.3}}, {{}}), std::invalid_argument);
}

// A stance-like moment profile replayed through the admittance controller
// with a flat gait table (constant equilibrium q_e): the controller renders
// q = q_e + M/K_d, so the predicted quasi-stiffness is K_d itself.
TEST(ReplayTest, PredictedQuasiStiffnessFollowsKd) {
  datasets::Session s;
  const double dt = 0.01;
  for (int stride = 0; stride < 6; ++stride) {
    for (int i = 0; i < 147; ++i) {
      const double t = (stride * 147 + i) * dt;
      const double phase = i / 147.0;
      const double m = phase < 0.6 ? 70.0 * std::pow(std::sin(datasets::units::kPi * phase / 0.6), 2) : 0.0;
      s.prosthesis.time_s.push_back(t);
      s.prosthesis.ankle_moment_nm.push_back(m);
      s.prosthesis.ankle_angle_rad.push_back(0.0);
      s.prosthesis.motor_position_m.push_back(0.0);
      s.prosthesis.tibia_gyro_rad_per_s.push_back(1.5 * std::sin(2 * datasets::units::kPi * phase));
    }
  }
  controllers::ParameterBlock flat = controllers::MakeDefaultParameterBlock();
  for (float& v : flat.gait_lut.values) v = 0.0f;
  const ReplayPrediction soft = ReplayLoggedTrial(s, flat, 10.0, 0.45, 0.0);
  const ReplayPrediction stiff = ReplayLoggedTrial(s, flat, 20.0, 0.45, 0.0);
  EXPECT_GT(soft.strides_used, 10);
  EXPECT_GT(stiff.quasi_stiffness_nm_per_deg, soft.quasi_stiffness_nm_per_deg);
  constexpr double kTolerance = 0.03;
  EXPECT_NEAR(soft.quasi_stiffness_nm_per_deg, 10.0, kTolerance * 10.0);
  EXPECT_NEAR(stiff.quasi_stiffness_nm_per_deg, 20.0, kTolerance * 20.0);
  EXPECT_EQ(soft.faults, 0);
  EXPECT_TRUE(std::isfinite(soft.ankle_angle_min_deg));
}

}  // namespace
}  // namespace ankletune::tuning
