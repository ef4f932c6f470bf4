#include "gait/statistics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-12;

TEST(Statistics, MeanAndSampleSd) {
  // 2, 4, 4, 4, 5, 5, 7, 9: mean 5, Σ(x − 5)² = 32, sample SD √(32/7).
  const MeanSd m = ComputeMeanSd({2, 4, 4, 4, 5, 5, 7, 9}, "x");
  EXPECT_NEAR(m.mean, 5.0, kTolerance);
  EXPECT_NEAR(m.sd, std::sqrt(32.0 / 7.0), kTolerance);
  EXPECT_EQ(m.n, 8u);
  EXPECT_EQ(ComputeMeanSd({3.0}, "x").sd, 0.0);
}

TEST(Statistics, RejectsEmptyAndNonFinite) {
  EXPECT_THROW(ComputeMeanSd({}, "x"), datasets::InputError);
  EXPECT_THROW(ComputeMeanSd({1.0, NAN}, "x"), datasets::InputError);
}

TEST(Statistics, SlopeOfExactLine) {
  EXPECT_NEAR(LeastSquaresSlope({0, 1, 2, 3}, {1, 3.5, 6, 8.5}), 2.5, kTolerance);
  // y = x² on {−1, 0, 1}: symmetric, slope 0.
  EXPECT_NEAR(LeastSquaresSlope({-1, 0, 1}, {1, 0, 1}), 0.0, kTolerance);
  EXPECT_THROW(LeastSquaresSlope({1, 1}, {0, 1}), datasets::InputError);
  // Intercept at x = 0 of an exact line sampled away from 0.
  const LineFit line = LeastSquaresLine({4, 5, 6, 7}, {11, 13.5, 16, 18.5});
  EXPECT_NEAR(line.slope, 2.5, kTolerance);
  EXPECT_NEAR(line.intercept, 1.0, kTolerance);
  // By hand: x̄ = 1.5, ȳ = 2, Sxy = 3, Sxx = 5 → slope 0.6, intercept 2 − 0.6·1.5.
  const LineFit noisy = LeastSquaresLine({0, 1, 2, 3}, {1.5, 0.5, 3.5, 2.5});
  EXPECT_NEAR(noisy.slope, 0.6, kTolerance);
  EXPECT_NEAR(noisy.intercept, 1.1, kTolerance);
}

}  // namespace
}  // namespace ankletune::gait
