#include "gait/stride_normalise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "datasets/input_error.h"
#include "gait/lyapunov.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-9;

TEST(StrideNormalise, StridesOfDifferentLengthMapToTheSamePhase) {
  // x(t) = sin(2π · phase of t within its stride): every normalised stride
  // must read sin(2π j/N), whatever its duration (up to the linear
  // interpolation of a 10 kHz clock).
  const std::vector<double> strikes = {0.5, 1.9, 3.5, 4.8};
  std::vector<double> t, x;
  for (int i = 0; i <= 60000; ++i) {
    const double ti = 1e-4 * i;
    t.push_back(ti);
    double phase = datasets::kNaN;
    for (size_t k = 0; k + 1 < strikes.size(); ++k) {
      if (ti >= strikes[k] && ti < strikes[k + 1]) phase = (ti - strikes[k]) / (strikes[k + 1] - strikes[k]);
    }
    x.push_back(std::isnan(phase) ? 0.0 : std::sin(2 * M_PI * phase));
  }
  constexpr size_t kN = 50;
  const std::vector<double> out = NormaliseStrides(t, x, strikes, kN);
  ASSERT_EQ(out.size(), 3 * kN);
  for (size_t k = 0; k < 3; ++k) {
    for (size_t j = 1; j < kN; ++j) {
      EXPECT_NEAR(out[k * kN + j], std::sin(2 * M_PI * j / kN), 1e-3) << k << " " << j;
    }
  }
}

TEST(StrideNormalise, LinearSignalIsInterpolatedExactly) {
  std::vector<double> t, x;
  for (int i = 0; i <= 300; ++i) {
    t.push_back(0.01 * i);
    x.push_back(2.0 + 3.0 * 0.01 * i);
  }
  const std::vector<double> out = NormaliseStrides(t, x, {0.123, 1.456, 2.9}, 10);
  for (size_t j = 0; j < 10; ++j) {
    EXPECT_NEAR(out[j], 2.0 + 3.0 * (0.123 + 1.333 * j / 10.0), kTolerance);
    EXPECT_NEAR(out[10 + j], 2.0 + 3.0 * (1.456 + 1.444 * j / 10.0), kTolerance);
  }
}

TEST(StrideNormalise, RejectsBadBoundaries) {
  const std::vector<double> t = {0, 1, 2, 3}, x = {0, 1, 2, 3};
  EXPECT_THROW(NormaliseStrides(t, x, {0.5}, 10), datasets::InputError);
  EXPECT_THROW(NormaliseStrides(t, x, {1.0, 0.5}, 10), datasets::InputError);
  EXPECT_THROW(NormaliseStrides(t, x, {0.5, 3.5}, 10), datasets::InputError);
}

TEST(StrideNormalise, RunIsResampledUniformlyOverTheWholeSpan) {
  // x(t) = t² on a 10 kHz clock; strides of 1.0, 1.5 and 0.5 s. The run is
  // 3 s for 3 × 10 samples, so sample j is read at 0.2 + 0.1·j s whatever
  // the stride it falls in; the foot strikes at 1.2 and 2.7 s are not on
  // samples 10 and 20 (as they would be stride by stride).
  std::vector<double> t, x;
  for (int i = 0; i <= 40000; ++i) {
    t.push_back(1e-4 * i);
    x.push_back(t.back() * t.back());
  }
  const std::vector<double> strikes = {0.2, 1.2, 2.7, 3.2};
  const std::vector<double> run = NormaliseRun(t, x, strikes, 10);
  ASSERT_EQ(run.size(), 30u);
  for (size_t j = 0; j < run.size(); ++j) {
    const double tj = 0.2 + 0.1 * static_cast<double>(j);
    // Linear interpolation of t² between clock ticks h apart errs by ≤ h²/4.
    EXPECT_NEAR(run[j], tj * tj, 1e-8 / 4 + 1e-12) << j;
  }
  const std::vector<double> per_stride = NormaliseStrides(t, x, strikes, 10);
  EXPECT_NEAR(per_stride[10], 1.2 * 1.2, 1e-8);
  EXPECT_NEAR(run[10], 1.2 * 1.2, 1e-8);  // 0.2 + 1.0: the first stride is the mean
  EXPECT_NEAR(per_stride[20], 2.7 * 2.7, 1e-8);
  EXPECT_NEAR(run[20], 2.2 * 2.2, 1e-8);
  EXPECT_THROW(NormaliseRun(t, x, {0.5}, 10), datasets::InputError);
  EXPECT_THROW(NormaliseRun(t, x, {1.0, 0.5}, 10), datasets::InputError);
  EXPECT_THROW(NormaliseRun(t, x, {0.5, 4.5}, 10), datasets::InputError);
}

TEST(StrideNormalise, NamesRoundTrip) {
  const TimeNormalisation run = ParseTimeNormalisation("run", "x");
  EXPECT_EQ(run, TimeNormalisation::kRun);
  EXPECT_STREQ(TimeNormalisationName(run), "run");
  const TimeNormalisation by_stride = ParseTimeNormalisation("stride", "x");
  EXPECT_EQ(by_stride, TimeNormalisation::kPerStride);
  EXPECT_STREQ(TimeNormalisationName(by_stride), "stride");
  try {
    ParseTimeNormalisation("global", "--lyapunov-normalisation");
    ADD_FAILURE() << "'global' was accepted";
  } catch (const datasets::InputError& e) {
    EXPECT_STREQ(e.what(), "--lyapunov-normalisation: 'global' is neither 'run' nor 'stride'");
  }
}

// A walker whose only variability is its timing: x(t) = sin 2πφ(t) + cos 4πφ(t)
// with φ advancing one per stride and each stride's duration drawn around
// 1 s (2 % SD, persistent as human stride times are: an AR(1) with
// coefficient 0.9). Normalised stride by stride the series is one cycle
// repeated exactly, so neighbours never separate (λ_L ≈ 0); resampled over
// the run, the timing drift survives and neighbours drift apart over the
// following strides (λ_L > 0). The test is the mechanism: the first result
// is the closed form (an exactly periodic series), the second its negation.
TEST(StrideNormalise, TimingDriftSurvivesOnlyTheRunNormalisation) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> strikes = {0.0};
  double dev = 0.0;
  for (int k = 0; k < 160; ++k) {
    dev = 0.9 * dev + std::sqrt(1 - 0.81) * 0.02 * gauss(rng);
    strikes.push_back(strikes.back() + 1.0 + dev);
  }
  std::vector<double> t, x;
  size_t k = 0;
  for (double ti = 0.0; ti <= strikes.back(); ti += 0.005) {
    while (k + 2 < strikes.size() && strikes[k + 1] <= ti) ++k;
    const double phi = static_cast<double>(k) + (ti - strikes[k]) / (strikes[k + 1] - strikes[k]);
    t.push_back(ti);
    x.push_back(std::sin(2 * M_PI * phi) + 0.5 * std::cos(4 * M_PI * phi) +
                1e-3 * gauss(rng));  // the sensor's noise, so neighbours are not exact copies
  }
  strikes.resize(151);  // 150 strides
  LyapunovOptions o;
  o.delay = 10;
  o.dim = 4;
  const LyapunovResult by_stride = ComputeLyapunov(NormaliseStrides(t, x, strikes, 100), o);
  const LyapunovResult by_run = ComputeLyapunov(NormaliseRun(t, x, strikes, 100), o);
  EXPECT_LT(std::fabs(by_stride.lambda_l), 0.005) << by_stride.lambda_l;
  EXPECT_GT(by_run.lambda_l, 0.02) << by_run.lambda_l;
}

TEST(StrideNormalise, LongestContiguousRunSkipsHoles) {
  std::vector<Stride> s;
  auto add = [&](double a, double b, bool kept) {
    Stride st;
    st.start_s = a;
    st.end_s = b;
    st.kept = kept;
    s.push_back(st);
  };
  add(0, 1, true);
  add(1, 2, true);
  add(2, 3, false);  // excluded: breaks the run
  add(3, 4, true);
  add(4, 5, true);
  add(5, 6, true);
  add(6.5, 7.5, true);  // gap in time: breaks the run
  EXPECT_EQ(LongestContiguousRun(s), (std::vector<double>{3, 4, 5, 6}));
  EXPECT_TRUE(LongestContiguousRun({}).empty());
}

// `ankletune lyapunov --strides K`: a column of K strides resampled to
// K·N samples, the end point excluded (the paper's 150 strides ↔ 15000
// points). A column already of K·N samples passes unchanged, and a stride
// of period N' samples becomes one of N samples with its phase kept to the
// last stride (closed form: sin(2π j / N)).
TEST(StrideNormalise, StrideSeriesOfKTimesNSamplesIsUnchanged) {
  std::vector<double> x(15000);
  for (size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.0628 * static_cast<double>(i)) + 0.001 * static_cast<double>(i % 7);
  EXPECT_EQ(ResampleStrideSeries(x, 15000), x);

  constexpr size_t kStrides = 150, kFrom = 120, kTo = 100;
  std::vector<double> y(kStrides * kFrom);
  for (size_t i = 0; i < y.size(); ++i) y[i] = std::sin(2.0 * M_PI * static_cast<double>(i) / kFrom);
  const std::vector<double> r = ResampleStrideSeries(y, kStrides * kTo);
  ASSERT_EQ(r.size(), kStrides * kTo);
  // Linear interpolation of a sine sampled 120 times a period: error below
  // (2π/120)²/8 = 3.4e-4.
  for (size_t j = 0; j < r.size(); ++j) {
    ASSERT_NEAR(r[j], std::sin(2.0 * M_PI * static_cast<double>(j) / kTo), 3.5e-4) << j;
  }
}

// analyze's run normalisation keeps the same convention: K strides give
// K·N samples at s_0 + span·j/(K·N), the last one a sample step before s_K.
TEST(StrideNormalise, RunNormalisationExcludesTheEndPoint) {
  std::vector<double> t, x;
  for (int i = 0; i <= 1000; ++i) {
    t.push_back(0.01 * i);
    x.push_back(0.01 * i);  // x = t: the output is the sample times
  }
  const std::vector<double> b = {1.0, 2.1, 3.0, 4.2};
  const std::vector<double> r = NormaliseRun(t, x, b, 100);
  ASSERT_EQ(r.size(), 300u);
  EXPECT_NEAR(r.front(), 1.0, 1e-12);
  EXPECT_NEAR(r.back(), 4.2 - 3.2 / 300.0, 1e-12);
}

}  // namespace
}  // namespace ankletune::gait
