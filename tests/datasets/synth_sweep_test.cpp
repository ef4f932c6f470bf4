// Synthetic calibration sweeps (datasets/synth/sweep_generator.h): the known
// truth, noise, outliers, hysteresis, branches and coverage come out as set.
#include "datasets/synth/sweep_generator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "datasets/input_error.h"

namespace ankletune::datasets::synth {
namespace {

// A plane with a bend, standing in for the SEA surface (datasets/ does not
// see controllers/); the generator must not care what the truth is.
double Truth(double x, double q) { return 20000.0 * x + 50.0 * q + 3.0 * std::sin(4.0 * q); }

constexpr double kOutlierThresholdNm = 8.0;  // 16 sigma: only gross outliers exceed it

TEST(SynthSweep, SameSeedSameSweepOtherSeedOtherNoise) {
  SweepGeneratorOptions o;
  o.n_samples = 2000;
  const CalibrationSweep a = GenerateSweep(Truth, o);
  const CalibrationSweep b = GenerateSweep(Truth, o);
  EXPECT_EQ(a.moment_nm, b.moment_nm);
  o.seed = 2;
  const CalibrationSweep c = GenerateSweep(Truth, o);
  EXPECT_NE(a.moment_nm, c.moment_nm);
  EXPECT_EQ(a.motor_position_m, c.motor_position_m);  // same trajectory
}

TEST(SynthSweep, NoiseOutliersAndHysteresisAsSet) {
  SweepGeneratorOptions o;
  o.n_samples = 100000;
  o.noise_sigma_nm = 0.5;
  o.outlier_fraction = 0.03;
  o.outlier_magnitude_nm = 20.0;
  o.hysteresis_gap_nm = 2.0;
  const CalibrationSweep s = GenerateSweep(Truth, o);
  ASSERT_EQ(s.size(), o.n_samples);
  size_t outliers = 0, inliers = 0;
  double sum_sq = 0.0, sum_load = 0.0, sum_unload = 0.0;
  size_t n_load = 0, n_unload = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double e = s.moment_nm[i] - Truth(s.motor_position_m[i], s.ankle_angle_rad[i]);
    if (std::abs(e) > kOutlierThresholdNm) {
      ++outliers;
      EXPECT_NEAR(std::abs(e), 20.0, 4.0);  // ±20 N·m plus noise
      continue;
    }
    const bool loading = s.branch[i] == SweepBranch::kLoading;
    const double centred = e - (loading ? 1.0 : -1.0);
    sum_sq += centred * centred;
    ++inliers;
    if (loading) {
      sum_load += e;
      ++n_load;
    } else {
      sum_unload += e;
      ++n_unload;
    }
  }
  constexpr double kFractionTolerance = 0.003;  // ~3 binomial sd at n = 1e5
  EXPECT_NEAR(static_cast<double>(outliers) / s.size(), 0.03, kFractionTolerance);
  EXPECT_NEAR(std::sqrt(sum_sq / inliers), 0.5, 0.01);
  EXPECT_NEAR(sum_load / n_load - sum_unload / n_unload, 2.0, 0.02);
}

TEST(SynthSweep, BranchFollowsMotionDirection) {
  SweepGeneratorOptions o;
  o.n_samples = 20000;
  const CalibrationSweep s = GenerateSweep(Truth, o);
  size_t agree = 0, compared = 0;
  for (size_t i = 1; i + 1 < s.size(); ++i) {
    const double dx = s.motor_position_m[i + 1] - s.motor_position_m[i - 1];
    if (std::abs(dx) < 1e-9) continue;
    ++compared;
    agree += (dx > 0.0) == (s.branch[i] == SweepBranch::kLoading);
  }
  // Only the turning points of the triangle wave may disagree.
  EXPECT_GT(static_cast<double>(agree) / compared, 0.99);
  for (size_t i = 1; i < s.size(); ++i) EXPECT_GT(s.time_s[i], s.time_s[i - 1]);
  o.label_branches = false;
  const CalibrationSweep u = GenerateSweep(Truth, o);
  for (auto b : u.branch) ASSERT_EQ(b, SweepBranch::kUnknown);
}

TEST(SynthSweep, CoverageIsUnevenCornersEmpty) {
  SweepGeneratorOptions o;
  o.n_samples = 50000;
  o.coverage_unevenness = 0.5;
  const CalibrationSweep s = GenerateSweep(Truth, o);
  const double x_span = o.motor_max_m - o.motor_min_m;
  size_t corner = 0, centre = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const double xn = (s.motor_position_m[i] - o.motor_min_m) / x_span;
    const double qn = (s.ankle_angle_rad[i] - o.angle_min_rad) / (o.angle_max_rad - o.angle_min_rad);
    ASSERT_GE(xn, -1e-12);
    ASSERT_LE(xn, 1.0 + 1e-12);
    ASSERT_GE(qn, -1e-12);
    ASSERT_LE(qn, 1.0 + 1e-12);
    if (xn > 0.85 && qn > 0.9) ++corner;
    if (std::abs(xn - 0.5) < 0.1 && std::abs(qn - 0.5) < 0.1) ++centre;
  }
  // At the angle extreme the travel is 1 - 0.5 = 50 %: x stays within 0.25..0.75.
  EXPECT_EQ(corner, 0u);
  EXPECT_GT(centre, 0u);
}

TEST(SynthSweep, InvalidOptionsNameTheField) {
  SweepGeneratorOptions o;
  o.outlier_fraction = 1.5;
  try {
    GenerateSweep(Truth, o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outlier_fraction"), std::string::npos) << e.what();
  }
  o = SweepGeneratorOptions{};
  o.motor_max_m = o.motor_min_m;
  EXPECT_THROW(GenerateSweep(Truth, o), InputError);
}

}  // namespace
}  // namespace ankletune::datasets::synth
