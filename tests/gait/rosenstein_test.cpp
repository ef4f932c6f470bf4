// Rosenstein's divergence: against a brute-force implementation written
// here, on the Lorenz attractor (known exponent 0.906) and on a stable noisy
// limit cycle (λ_L ≈ 0).
#include "gait/rosenstein.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "datasets/input_error.h"
#include "gait/ami.h"
#include "tests/gait/stability_signals.h"

namespace ankletune::gait {
namespace {

constexpr double kCurveTolerance = 1e-9;

// Direct definition: nearest neighbour by scanning, distances with sqrt and
// std::log, averaged per offset.
std::vector<double> BruteDivergence(const std::vector<double>& x, size_t d, size_t tau,
                                    size_t m, size_t exclusion) {
  const size_t n_emb = x.size() - (d - 1) * tau;
  const size_t n_ref = n_emb - m;
  auto dist = [&](size_t a, size_t b) {
    double s = 0;
    for (size_t k = 0; k < d; ++k) s += (x[a + k * tau] - x[b + k * tau]) * (x[a + k * tau] - x[b + k * tau]);
    return std::sqrt(s);
  };
  std::vector<double> sum(m + 1, 0.0);
  double pairs = 0;
  for (size_t j = 0; j < n_ref; ++j) {
    size_t best = n_ref;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < n_ref; ++k) {
      if ((k > j ? k - j : j - k) <= exclusion) continue;
      const double dd = dist(j, k);
      if (dd < best_d) {
        best_d = dd;
        best = k;
      }
    }
    pairs += 1;
    for (size_t i = 0; i <= m; ++i) sum[i] += std::log(dist(j + i, best + i));
  }
  for (auto& s : sum) s /= pairs;
  return sum;
}

TEST(Rosenstein, CurveMatchesBruteForce) {
  const std::vector<double> x = testing::LorenzX(1500, 1000);
  DivergenceOptions o;
  o.dim = 3;
  o.delay = 11;
  o.samples_per_stride = 100;
  o.tracked_strides = 2;
  o.exclusion_samples = 50;
  const DivergenceCurve c = RosensteinDivergence(x, o);
  const std::vector<double> ref = BruteDivergence(x, 3, 11, 200, 50);
  ASSERT_EQ(c.mean_log_distance.size(), ref.size());
  for (size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(c.mean_log_distance[i], ref[i], kCurveTolerance) << "i = " << i;
  }
}

// A noisy cycle that turns exactly periodic half-way: neighbour pairs one
// or more periods apart reach distance exactly 0 once both ends are in the
// periodic half, so the shared rows of one shift k − j meet zeros and fall
// back to pair-by-pair sums, which count a pair only where its distance is
// > 0. Reference: the direct definition with the same rule.
TEST(Rosenstein, PairsReachingZeroDistanceMatchBruteForce) {
  constexpr size_t kPeriod = 50, kNoisy = 600, kTotal = 1200;
  constexpr size_t kDim = 3, kTau = 5, kTracked = 100, kExclusion = 60;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> x(kTotal);
  for (size_t t = 0; t < kTotal; ++t) {
    const double phase = 2.0 * M_PI * static_cast<double>(t % kPeriod) / kPeriod;
    x[t] = std::sin(phase) + 0.3 * std::sin(2.0 * phase) + (t < kNoisy ? noise(rng) : 0.0);
  }
  DivergenceOptions o;
  o.dim = kDim;
  o.delay = kTau;
  o.samples_per_stride = kPeriod;
  o.tracked_strides = static_cast<double>(kTracked) / kPeriod;
  o.exclusion_samples = kExclusion;
  const DivergenceCurve c = RosensteinDivergence(x, o);

  const size_t n_ref = kTotal - (kDim - 1) * kTau - kTracked;
  auto dist = [&](size_t a, size_t b) {
    double s = 0.0;
    for (size_t k = 0; k < kDim; ++k) s += (x[a + k * kTau] - x[b + k * kTau]) * (x[a + k * kTau] - x[b + k * kTau]);
    return std::sqrt(s);
  };
  std::vector<double> sum(kTracked + 1, 0.0), count(kTracked + 1, 0.0);
  size_t pairs = 0, zero_terms = 0;
  for (size_t j = 0; j < n_ref; ++j) {
    size_t best = n_ref;
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < n_ref; ++k) {
      if ((k > j ? k - j : j - k) <= kExclusion) continue;
      const double dd = dist(j, k);
      if (dd < best_d) {
        best_d = dd;
        best = k;
      }
    }
    if (!(best_d > 0.0)) continue;
    ++pairs;
    for (size_t i = 0; i <= kTracked; ++i) {
      const double dd = dist(j + i, best + i);
      if (dd > 0.0) {
        sum[i] += std::log(dd);
        count[i] += 1.0;
      } else {
        ++zero_terms;
      }
    }
  }
  ASSERT_GT(zero_terms, 0u) << "the series should produce zero distances";
  EXPECT_EQ(c.n_pairs, pairs);
  ASSERT_EQ(c.mean_log_distance.size(), kTracked + 1);
  for (size_t i = 0; i <= kTracked; ++i) {
    if (count[i] == 0.0) {
      EXPECT_EQ(c.mean_log_distance[i], -std::numeric_limits<double>::infinity()) << "i = " << i;
    } else {
      EXPECT_NEAR(c.mean_log_distance[i], sum[i] / count[i], kCurveTolerance) << "i = " << i;
    }
  }
}

// Overlapping windows through one shared neighbour search: each window's
// curve is exactly (same pairs, same bits) the window analysed alone.
// Lorenz neighbours lie anywhere in time, so many fall outside a given
// window and the per-window restriction of the search is exercised.
void ExpectWindowsEqualAlone(const std::vector<double>& x, const DivergenceOptions& o,
                             size_t window, size_t step, size_t n_windows, unsigned threads) {
  const std::vector<WindowDivergence> shared =
      RosensteinDivergenceWindows(x, o, window, step, n_windows, threads);
  ASSERT_EQ(shared.size(), n_windows);
  for (size_t w = 0; w < n_windows; ++w) {
    const std::vector<double> segment(x.begin() + static_cast<long>(w * step),
                                      x.begin() + static_cast<long>(w * step + window));
    SCOPED_TRACE("window " + std::to_string(w));
    bool alone_ok = true;
    DivergenceCurve alone;
    try {
      alone = RosensteinDivergence(segment, o);
    } catch (const datasets::InputError& e) {
      alone_ok = false;
      EXPECT_EQ(shared[w].error, e.what());
    }
    ASSERT_EQ(shared[w].curve.has_value(), alone_ok) << shared[w].error;
    if (!alone_ok) continue;
    EXPECT_EQ(shared[w].curve->n_pairs, alone.n_pairs);
    ASSERT_EQ(shared[w].curve->mean_log_distance.size(), alone.mean_log_distance.size());
    for (size_t i = 0; i < alone.mean_log_distance.size(); ++i) {
      ASSERT_EQ(shared[w].curve->mean_log_distance[i], alone.mean_log_distance[i]) << "i = " << i;
    }
  }
}

TEST(Rosenstein, SharedWindowSearchEqualsEachWindowAlone) {
  const std::vector<double> x = testing::LorenzX(3000, 1000);
  DivergenceOptions o;
  o.dim = 3;
  o.delay = 11;
  o.samples_per_stride = 100;
  o.tracked_strides = 2;
  o.exclusion_samples = 50;
  ExpectWindowsEqualAlone(x, o, 1500, 60, 10, 1);
  ExpectWindowsEqualAlone(x, o, 1500, 60, 10, 2);
  ExpectWindowsEqualAlone(x, o, 2000, 1, 7, 1);  // step of one sample
  o.dim = 1;                                      // the sorted-line index
  ExpectWindowsEqualAlone(x, o, 1200, 150, 6, 1);
  // Against the definition too, for one window.
  o.dim = 3;
  const std::vector<WindowDivergence> shared = RosensteinDivergenceWindows(x, o, 1500, 60, 10);
  const std::vector<double> window3(x.begin() + 180, x.begin() + 180 + 1500);
  const std::vector<double> ref = BruteDivergence(window3, 3, 11, 200, 50);
  for (size_t i = 0; i < ref.size(); ++i) {
    EXPECT_NEAR(shared[3].curve->mean_log_distance[i], ref[i], kCurveTolerance) << "i = " << i;
  }
}

TEST(Rosenstein, SharedWindowsWithAHoleOrNoOverlap) {
  std::vector<double> x = testing::LorenzX(3000, 1000);
  DivergenceOptions o;
  o.dim = 3;
  o.delay = 11;
  o.samples_per_stride = 100;
  o.tracked_strides = 2;
  o.exclusion_samples = 50;
  // Windows 1500 long: n_ref = 1500 − 22 − 200 = 1278 < step 1400, so the
  // windows do not overlap enough to share; each is then analysed alone.
  ExpectWindowsEqualAlone(x, o, 1500, 1400, 2, 1);
  // A NaN in the last window only: that window reports it, the others are as alone.
  x[2000] = std::nan("");  // window 9 (540 … 2039) only
  ExpectWindowsEqualAlone(x, o, 1500, 60, 10, 2);
  const std::vector<WindowDivergence> holed = RosensteinDivergenceWindows(x, o, 1500, 60, 10);
  EXPECT_NE(holed[9].error.find("not finite"), std::string::npos) << holed[9].error;
  EXPECT_TRUE(holed[0].curve.has_value());
  EXPECT_THROW(RosensteinDivergenceWindows(x, o, 1500, 60, 30), datasets::InputError);
}

TEST(Rosenstein, LorenzLargestExponent) {
  // Acceptance: 10 000 points after the transient, 100 samples per "stride"
  // (1 stride = 1 time unit), d = 3, τ from AMI, exclusion 100; slope over
  // 1-4 strides within 10 % of 0.906.
  constexpr double kLorenzLambda = 0.906;
  constexpr double kRelativeTolerance = 0.10;
  const std::vector<double> x = testing::LorenzX(10000, 2000);
  const AmiDelay tau = FirstMinimumDelay(x, AmiOptions{});
  DivergenceOptions o;
  o.dim = 3;
  o.delay = tau.delay;
  o.samples_per_stride = 100;
  o.tracked_strides = 5;
  o.exclusion_samples = 100;
  const DivergenceCurve c = RosensteinDivergence(x, o);
  const double slope = FitDivergenceSlope(c, 1.0, 4.0);
  EXPECT_NEAR(slope, kLorenzLambda, kRelativeTolerance * kLorenzLambda) << "τ = " << tau.delay;
}

TEST(Rosenstein, NoisyLimitCycleHasFlatLongTermDivergence) {
  constexpr double kFlatTolerance = 0.05;
  const std::vector<double> x =
      testing::GaitLikeVelocity(150, 100, {0.05, 0.12, 0.03, 0.02}, 0.02, 0.004, 17);
  DivergenceOptions o;
  o.dim = 5;
  o.delay = 10;
  o.samples_per_stride = 100;
  o.tracked_strides = 10;
  const DivergenceCurve c = RosensteinDivergence(x, o);
  EXPECT_NEAR(FitDivergenceSlope(c, 4.0, 10.0), 0.0, kFlatTolerance);
  // Neighbours start close and separate within the first stride.
  EXPECT_GT(FitDivergenceSlope(c, 0.0, 1.0), 0.0);
}

TEST(Rosenstein, RejectsBadInput) {
  DivergenceOptions o;
  o.dim = 3;
  o.delay = 5;
  EXPECT_THROW(RosensteinDivergence(std::vector<double>(5000, 1.0), o), datasets::InputError);
  std::vector<double> x = testing::LorenzX(5000, 500);
  EXPECT_THROW(RosensteinDivergence(std::vector<double>(x.begin(), x.begin() + 1100), o),
               datasets::InputError);
  x[2500] = std::nan("");
  EXPECT_THROW(RosensteinDivergence(x, o), datasets::InputError);
  const DivergenceCurve c = RosensteinDivergence(testing::LorenzX(5000, 500), o);
  EXPECT_THROW(FitDivergenceSlope(c, 4.0, 12.0), datasets::InputError);
  EXPECT_THROW(FitDivergenceSlope(c, 1.0, 1.0), datasets::InputError);
}

// --exclusion 0 is a Theiler window of 0 (any other sample may be the
// neighbour), never replaced by one stride; unset is one stride.
TEST(Rosenstein, ExclusionOfZeroIsKept) {
  DivergenceOptions o;
  o.samples_per_stride = 100.0;
  EXPECT_EQ(o.exclusion(), 100u);
  o.exclusion_samples = 0;
  EXPECT_EQ(o.exclusion(), 0u);
  // The search runs with the window of 0: pairs are found on a sine.
  std::vector<double> x(3000);
  for (size_t i = 0; i < x.size(); ++i) x[i] = std::sin(0.0731 * static_cast<double>(i));
  o.dim = 2;
  o.delay = 5;
  o.tracked_strides = 1.0;
  const DivergenceCurve c = RosensteinDivergence(x, o);
  EXPECT_GT(c.n_pairs, 0u);
}

}  // namespace
}  // namespace ankletune::gait
