// Moving average, linear resampling and first differences against values
// worked out by hand and closed-form signals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "gait/signal.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-12;

TEST(Signal, MovingAverageMatchesHandComputedMovmean) {
  // MATLAB movmean([1..6], 4): windows [i-2, i+1], shrinking at the ends.
  const std::vector<double> x = {1, 2, 3, 4, 5, 6};
  const std::vector<double> want = {1.5, 2.0, 2.5, 3.5, 4.5, 5.0};
  const std::vector<double> y = MovingAverage(x, 4);
  for (size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(y[i], want[i], kTolerance) << i;
  // Odd window: centred.
  const std::vector<double> y3 = MovingAverage(x, 3);
  EXPECT_NEAR(y3[0], 1.5, kTolerance);
  EXPECT_NEAR(y3[2], 3.0, kTolerance);
  EXPECT_NEAR(y3[5], 5.5, kTolerance);
}

TEST(Signal, MovingAverageOfTenKeepsConstantsAndPropagatesNaN) {
  std::vector<double> x(30, 2.0);
  x[15] = std::nan("");
  const std::vector<double> y = MovingAverage(x);
  EXPECT_NEAR(y[0], 2.0, kTolerance);
  EXPECT_NEAR(y[29], 2.0, kTolerance);
  // window 10 = 5 before, 4 after: samples 11..20 see the NaN at 15.
  EXPECT_FALSE(std::isnan(y[10]));
  for (size_t i = 11; i <= 20; ++i) EXPECT_TRUE(std::isnan(y[i])) << i;
  EXPECT_FALSE(std::isnan(y[21]));
}

TEST(Signal, ResampleLinearFrom65To100HzIsExactOnLines) {
  std::vector<double> t65, x65;
  for (int i = 0; i < 650; ++i) {
    t65.push_back(i / 65.0);
    x65.push_back(2.0 - 0.5 * i / 65.0);
  }
  const std::vector<double> t100 = UniformTime(0.0, t65.back(), 100.0);
  ASSERT_EQ(t100.size(), 999u);  // floor(649 / 65 * 100) + 1
  const std::vector<double> y = ResampleLinear(t65, x65, t100);
  for (size_t i = 0; i < t100.size(); ++i) EXPECT_NEAR(y[i], 2.0 - 0.5 * t100[i], 1e-12) << i;
  EXPECT_TRUE(std::isnan(ResampleLinear(t65, x65, {-0.01, 100.0})[0]));
  EXPECT_TRUE(std::isnan(ResampleLinear(t65, x65, {-0.01, 100.0})[1]));
}

TEST(Signal, FirstDifferenceOfAQuadratic) {
  // x = t^2 at dt: forward difference = 2t + dt exactly.
  constexpr double kDt = 0.01;
  std::vector<double> x;
  for (int i = 0; i < 50; ++i) x.push_back((i * kDt) * (i * kDt));
  const std::vector<double> d = FirstDifference(x, kDt);
  ASSERT_EQ(d.size(), x.size());
  for (size_t i = 0; i + 1 < x.size(); ++i) EXPECT_NEAR(d[i], 2 * (i * kDt) + kDt, 1e-9) << i;
  EXPECT_NEAR(d.back(), d[d.size() - 2], kTolerance);
  EXPECT_THROW(FirstDifference(x, 0.0), std::invalid_argument);
}

// Decimal time stamps as a session file holds them ("9.040000") against a
// grid built in floating point: a grid time a rounding step past a stamp
// must still take that stamp's value, not interpolate toward the empty
// sample after it (the PiG CoP lost a loaded sample at 9.04 s this way).
TEST(Signal, ResampleLinearTakesTheStampOfAGridTimeOneRoundingStepAway) {
  std::vector<double> t_in, x_in;
  char buf[32];
  for (int k = 724; k <= 958; ++k) {
    std::snprintf(buf, sizeof buf, "%.6f", k / 100.0);
    t_in.push_back(std::strtod(buf, nullptr));
    x_in.push_back(k <= 904 ? static_cast<double>(k) : std::nan(""));  // unloaded after 9.04 s
  }
  std::vector<double> t_out;  // the old grid: t0 + i / rate
  for (int i = 0; i <= 234; ++i) t_out.push_back(7.24 + i / 100.0);
  ASSERT_NE(t_out[180], t_in[180]);  // 9.040000000000001 vs 9.04: the case at hand
  const std::vector<double> y = ResampleLinear(t_in, x_in, t_out);
  for (int i = 0; i <= 180; ++i) EXPECT_EQ(y[static_cast<size_t>(i)], 724.0 + i) << t_out[static_cast<size_t>(i)];
  EXPECT_TRUE(std::isnan(y[181]));
}

// The grid itself from integer indices: (724 + i) / 100 is the double
// nearest each decimal stamp, so it meets the recorded stamps exactly.
TEST(Signal, UniformTimeBuildsTheGridFromIntegerSampleIndices) {
  const std::vector<double> t = UniformTime(7.24, 9.58, 100.0);
  ASSERT_EQ(t.size(), 235u);
  for (size_t i = 0; i < t.size(); ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", (724.0 + static_cast<double>(i)) / 100.0);
    EXPECT_EQ(t[i], std::strtod(buf, nullptr)) << i;
  }
  EXPECT_EQ(FirstSampleAtOrAfter(t, 9.04), 180u);
  EXPECT_EQ(FirstSampleAtOrAfter(t, 9.04 + 1e-12), 180u);  // a rounding step is the same sample
  EXPECT_EQ(FirstSampleAtOrAfter(t, 9.0401), 181u);
}

}  // namespace
}  // namespace ankletune::gait
