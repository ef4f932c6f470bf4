// The whole per-series chain (AMI → FNN → divergence → fits) and the
// windowed analysis on signals with known behaviour.
#include "gait/lyapunov.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "datasets/input_error.h"
#include "gait/embedding.h"
#include "gait/rosenstein.h"
#include "tests/gait/stability_signals.h"

namespace ankletune::gait {
namespace {

TEST(Lyapunov, LorenzWithAutomaticDelay) {
  constexpr double kLorenzLambda = 0.906;
  constexpr double kRelativeTolerance = 0.10;
  LyapunovOptions o;
  o.samples_per_stride = 100;
  o.dim = 3;
  o.exclusion_samples = 100;
  o.short_from = 1.0;
  o.short_to = 4.0;
  const LyapunovResult r = ComputeLyapunov(testing::LorenzX(10000, 2000), o);
  EXPECT_TRUE(r.delay_auto);
  EXPECT_FALSE(r.dim_auto);
  EXPECT_NEAR(r.lambda_s, kLorenzLambda, kRelativeTolerance * kLorenzLambda);
  EXPECT_EQ(r.n_points, 10000u);
  EXPECT_EQ(r.divergence.size(), 1001u);
}

// Gait-like CoM velocities: ML at the stride frequency, AP and VT dominated
// by the step frequency (2nd harmonic), as on a treadmill.
std::vector<double> Ml(unsigned seed) {
  return testing::GaitLikeVelocity(150, 100, {0.08, 0.01, 0.025, 0.004}, 0.02, 0.002, seed);
}
std::vector<double> Ap(unsigned seed) {
  return testing::GaitLikeVelocity(150, 100, {0.01, 0.10, 0.01, 0.035}, 0.02, 0.002, seed);
}
std::vector<double> Vt(unsigned seed) {
  return testing::GaitLikeVelocity(150, 100, {0.005, 0.12, 0.005, 0.03}, 0.02, 0.002, seed);
}

TEST(Lyapunov, GaitLikeDelayAndDimensionInPaperRanges) {
  // The paper's Table: τ ≈ 7-10 samples, d ≈ 3-4 at 100 samples per stride.
  const LyapunovOptions o;
  const std::vector<std::vector<double>> series = {Ml(1), Ap(2), Vt(3)};
  for (size_t k = 0; k < series.size(); ++k) {
    const LyapunovResult r = ComputeLyapunov(series[k], o);
    SCOPED_TRACE("direction " + std::to_string(k) + ": τ " + std::to_string(r.delay) +
                 ", d " + std::to_string(r.dim));
    // ML is dominated by the stride frequency, so its delay runs longer than
    // AP/VT (paper: 10 vs 7); allow up to 13 samples.
    EXPECT_GE(r.delay, 7u);
    EXPECT_LE(r.delay, 13u);
    EXPECT_GE(r.dim, 3u);
    EXPECT_LE(r.dim, 4u);
    // A stable orbit: no long-term divergence, positive short-term.
    EXPECT_NEAR(r.lambda_l, 0.0, 0.05) << "direction " << k;
    EXPECT_GT(r.lambda_s, 0.0) << "direction " << k;
  }
}

// With automatic d the divergence reuses FNN's walks of the embedding for
// its neighbour pairs; the curve must be bit for bit the separate search's.
TEST(Lyapunov, AutomaticDimensionGivesTheSeparateSearchesCurve) {
  const std::vector<double> x = Vt(5);
  LyapunovOptions o;
  const LyapunovResult r = ComputeLyapunov(x, o);
  ASSERT_TRUE(r.dim_auto);
  DivergenceOptions d;
  d.dim = r.dim;
  d.delay = r.delay;
  const DivergenceCurve separate = RosensteinDivergence(x, d);
  EXPECT_EQ(r.n_pairs, separate.n_pairs);
  ASSERT_EQ(r.divergence.size(), separate.mean_log_distance.size());
  for (size_t i = 0; i < r.divergence.size(); ++i) {
    ASSERT_EQ(r.divergence[i], separate.mean_log_distance[i]) << "i = " << i;
  }
  // The by-product itself (asked for explicitly, so it cannot silently be
  // skipped): FNN's pairs give the separate search's curve.
  DivergencePairsRequest request;
  request.exclusion = d.exclusion();
  request.tracked_samples = d.tracked_samples();
  const FnnResult f = FalseNearestNeighbours(x, r.delay, FnnOptions{}, &request);
  ASSERT_EQ(f.dim, r.dim);
  ASSERT_FALSE(f.divergence_pairs.empty()) << "fractions: " << f.fraction.size();
  const DivergenceCurve from_pairs = RosensteinDivergenceFromPairs(x, d, f.divergence_pairs);
  EXPECT_EQ(from_pairs.n_pairs, separate.n_pairs);
  for (size_t i = 0; i < separate.mean_log_distance.size(); ++i) {
    ASSERT_EQ(from_pairs.mean_log_distance[i], separate.mean_log_distance[i]) << "i = " << i;
  }
  EXPECT_THROW(RosensteinDivergenceFromPairs(x, d, std::vector<size_t>(10, kNoNeighbour)),
               datasets::InputError);
}

TEST(Lyapunov, RejectsFitRangesBeyondTrackedStrides) {
  LyapunovOptions o;
  o.long_to = 12.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("tracked"), std::string::npos);
  EXPECT_THROW(ComputeLyapunov(Ml(1), o), datasets::InputError);
}

TEST(Lyapunov, WindowsReduceWithFewerStridesAndSkipNaN) {
  const std::vector<double> x =
      testing::GaitLikeVelocity(40, 50, {0.01, 0.10, 0.01, 0.035}, 0.02, 0.002, 4);
  LyapunovOptions o;
  o.samples_per_stride = 50;
  o.delay = 5;
  o.dim = 4;
  o.tracked_strides = 5;
  o.long_from = 2;
  o.long_to = 5;
  WindowOptions w;
  w.window_strides = 30;
  w.n_windows = 15;  // needs 44 strides, 40 given: 11 windows
  const WindowedLyapunov full = ComputeWindowedLyapunov(x, 40, o, w);
  EXPECT_EQ(full.windows.size(), 11u);
  EXPECT_FALSE(full.reduction.empty());
  EXPECT_EQ(full.window_start_stride.front(), 0u);
  EXPECT_EQ(full.lambda_s.n, 11u);

  std::vector<double> holed = x;
  holed[39 * 50 + 10] = std::nan("");  // only the windows that reach stride 39
  const WindowedLyapunov partial = ComputeWindowedLyapunov(holed, 40, o, w);
  EXPECT_EQ(partial.windows.size(), 10u);
  ASSERT_EQ(partial.skipped.size(), 1u);
  EXPECT_NE(partial.skipped[0].find("not finite"), std::string::npos);
  // Windows untouched by the hole give the same numbers as before.
  EXPECT_DOUBLE_EQ(partial.windows[0].lambda_s, full.windows[0].lambda_s);

  EXPECT_THROW(ComputeWindowedLyapunov(std::vector<double>(10 * 50, 0.0), 10, o, w),
               datasets::InputError);
  EXPECT_THROW(ComputeWindowedLyapunov(x, 39, o, w), datasets::InputError);
}

TEST(Lyapunov, WindowsUseTheLastStridesAndThreadsAgree) {
  const std::vector<double> x =
      testing::GaitLikeVelocity(50, 50, {0.08, 0.01, 0.025, 0.004}, 0.02, 0.002, 8);
  LyapunovOptions o;
  o.samples_per_stride = 50;
  o.tracked_strides = 5;
  o.long_from = 2;
  o.long_to = 5;
  WindowOptions w;
  w.window_strides = 30;
  w.n_windows = 5;
  w.threads = 1;
  w.embedding_per_window = true;
  const WindowedLyapunov one = ComputeWindowedLyapunov(x, 50, o, w);
  w.threads = 2;
  const WindowedLyapunov two = ComputeWindowedLyapunov(x, 50, o, w);
  EXPECT_TRUE(one.reduction.empty());
  ASSERT_EQ(one.windows.size(), 5u);
  EXPECT_EQ(one.window_start_stride.front(), 16u);  // 50 − (30 + 4)
  for (size_t i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(one.windows[i].lambda_l, two.windows[i].lambda_l);
  // The first window equals the series analysed on its own.
  const std::vector<double> first(x.begin() + 16 * 50, x.begin() + 46 * 50);
  EXPECT_DOUBLE_EQ(ComputeLyapunov(first, o).lambda_s, one.windows[0].lambda_s);
}

TEST(Lyapunov, EmbeddingChosenOncePerTrialByDefault) {
  const std::vector<double> x =
      testing::GaitLikeVelocity(50, 50, {0.01, 0.10, 0.01, 0.035}, 0.02, 0.002, 9);
  LyapunovOptions o;
  o.samples_per_stride = 50;
  o.tracked_strides = 5;
  o.long_from = 2;
  o.long_to = 5;
  WindowOptions w;
  w.window_strides = 30;
  w.n_windows = 5;
  const WindowedLyapunov r = ComputeWindowedLyapunov(x, 50, o, w);
  ASSERT_EQ(r.windows.size(), 5u);
  EXPECT_EQ(r.delay.sd, 0.0);
  EXPECT_EQ(r.dim.sd, 0.0);
  EXPECT_FALSE(r.ami.empty());
  EXPECT_TRUE(r.windows[0].delay_auto);
  // The choice is the one AMI and FNN make on the 34 strides the windows cover.
  const std::vector<double> covered(x.begin() + 16 * 50, x.end());
  const size_t tau = FirstMinimumDelay(covered, [] {
                       AmiOptions a;
                       a.max_lag = 100;
                       return a;
                     }()).delay;
  EXPECT_EQ(r.windows[0].delay, tau);
  EXPECT_EQ(r.windows[0].dim, FalseNearestNeighbours(covered, tau, FnnOptions{}).dim);
  // And each window equals the series analysed alone with that embedding.
  LyapunovOptions fixed = o;
  fixed.delay = r.windows[2].delay;
  fixed.dim = r.windows[2].dim;
  const std::vector<double> third(x.begin() + 18 * 50, x.begin() + 48 * 50);
  EXPECT_DOUBLE_EQ(ComputeLyapunov(third, fixed).lambda_l, r.windows[2].lambda_l);

  // A NaN in one window: the per-trial choice falls back to per window, the
  // other windows still give numbers.
  std::vector<double> holed = x;
  holed[49 * 50 + 3] = std::nan("");
  const WindowedLyapunov h = ComputeWindowedLyapunov(holed, 50, o, w);
  EXPECT_EQ(h.windows.size(), 4u);
  EXPECT_NE(h.reduction.find("per window"), std::string::npos);
}

// The trial's divergence curve: mean and SD over the windows at every sample,
// lines over the λ ranges fitted to the mean curve. References: the windows'
// own curves averaged here, and a closed-form least-squares line.
TEST(Lyapunov, DivergenceCurveSummarisesTheWindows) {
  constexpr double kCurveTolerance = 1e-12;
  constexpr double kSlopeTolerance = 1e-9;      // LS slope is linear in y: equal up to rounding
  constexpr double kStableOrbitLambda = 0.05;   // a limit cycle: λ_L ≈ 0
  constexpr size_t kSps = 50;
  const std::vector<double> x =
      testing::GaitLikeVelocity(40, kSps, {0.01, 0.10, 0.01, 0.035}, 0.02, 0.002, 21);
  LyapunovOptions o;
  o.samples_per_stride = kSps;
  o.tracked_strides = 5;
  o.long_from = 2;
  o.long_to = 5;
  WindowOptions w;
  w.window_strides = 30;
  w.n_windows = 6;
  const WindowedLyapunov r = ComputeWindowedLyapunov(x, 40, o, w);
  ASSERT_EQ(r.windows.size(), 6u);
  const DivergenceSummary& d = r.divergence;
  const size_t n = 5 * kSps + 1;
  ASSERT_EQ(d.time_strides.size(), n);
  ASSERT_EQ(d.mean_ln_distance.size(), n);
  ASSERT_EQ(d.sd_ln_distance.size(), n);
  EXPECT_DOUBLE_EQ(d.time_strides.front(), 0.0);
  EXPECT_DOUBLE_EQ(d.time_strides[kSps], 1.0);
  EXPECT_DOUBLE_EQ(d.time_strides.back(), 5.0);
  for (size_t i = 0; i < n; i += 7) {
    double mean = 0.0;
    for (const LyapunovResult& win : r.windows) mean += win.divergence[i] / 6.0;
    double ss = 0.0;
    for (const LyapunovResult& win : r.windows) ss += std::pow(win.divergence[i] - mean, 2);
    EXPECT_NEAR(d.mean_ln_distance[i], mean, kCurveTolerance) << "sample " << i;
    EXPECT_NEAR(d.sd_ln_distance[i], std::sqrt(ss / 5.0), kCurveTolerance) << "sample " << i;
  }
  EXPECT_NEAR(d.short_fit.slope, r.lambda_s.mean, kSlopeTolerance);
  EXPECT_NEAR(d.long_fit.slope, r.lambda_l.mean, kSlopeTolerance);
  EXPECT_EQ(d.short_fit.from_strides, 0.0);
  EXPECT_EQ(d.short_fit.to_strides, 1.0);
  EXPECT_EQ(d.long_fit.from_strides, 2.0);
  EXPECT_EQ(d.long_fit.to_strides, 5.0);
  EXPECT_NEAR(d.long_fit.slope, 0.0, kStableOrbitLambda);
  // Intercept: closed-form LS line over samples 2·50 … 5·50 of the mean curve.
  double st = 0, sy = 0, stt = 0, sty = 0, m = 0;
  for (size_t i = 2 * kSps; i <= 5 * kSps; ++i) {
    const double t = static_cast<double>(i) / kSps, y = d.mean_ln_distance[i];
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
    m += 1;
  }
  const double slope = (m * sty - st * sy) / (m * stt - st * st);
  EXPECT_NEAR(d.long_fit.slope, slope, kSlopeTolerance);
  EXPECT_NEAR(d.long_fit.intercept, (sy - slope * st) / m, kSlopeTolerance);
}

// Short trials: fewer strides than 150 + 24 give fewer windows, fewer than
// 150 one window of all the strides (never padded), fewer than 20 an error.
TEST(Lyapunov, FewStridesReduceTheWindowsInsteadOfFailing) {
  LyapunovOptions o;  // 100 samples per stride, 10 strides tracked
  o.delay = 10;
  o.dim = 4;
  const WindowOptions w;  // 25 windows of 150 strides
  for (const size_t strides : {20u, 30u, 43u, 60u}) {
    SCOPED_TRACE(std::to_string(strides) + " strides");
    const std::vector<double> x =
        testing::GaitLikeVelocity(strides, 100, {0.01, 0.10, 0.01, 0.035}, 0.02, 0.002, 30);
    const WindowedLyapunov r = ComputeWindowedLyapunov(x, strides, o, w);
    ASSERT_EQ(r.windows.size(), 1u);
    EXPECT_EQ(r.window_strides, strides);
    EXPECT_EQ(r.window_start_stride.front(), 0u);
    EXPECT_NE(r.reduction.find("one window of " + std::to_string(strides) + " strides"),
              std::string::npos) << r.reduction;
    // The one window is the whole series, as analysed on its own.
    const LyapunovResult alone = ComputeLyapunov(x, o);
    EXPECT_EQ(r.windows[0].n_points, strides * 100);
    EXPECT_DOUBLE_EQ(r.windows[0].lambda_s, alone.lambda_s);
    EXPECT_DOUBLE_EQ(r.windows[0].lambda_l, alone.lambda_l);
    EXPECT_EQ(r.lambda_s.sd, 0.0);
    EXPECT_EQ(r.divergence.mean_ln_distance.size(), 1001u);
  }
  const std::vector<double> few =
      testing::GaitLikeVelocity(19, 100, {0.01, 0.10, 0.01, 0.035}, 0.02, 0.002, 31);
  try {
    ComputeWindowedLyapunov(few, 19, o, w);
    ADD_FAILURE() << "19 strides accepted";
  } catch (const datasets::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("19 strides, at least 20"), std::string::npos) << e.what();
  }
}

TEST(Lyapunov, FewerWindowsBetweenOneAndAllWindows) {
  LyapunovOptions o;
  o.delay = 10;
  o.dim = 3;
  const WindowOptions w;
  const std::vector<double> x =
      testing::GaitLikeVelocity(153, 100, {0.08, 0.01, 0.025, 0.004}, 0.02, 0.002, 32);
  const WindowedLyapunov r = ComputeWindowedLyapunov(x, 153, o, w);
  ASSERT_EQ(r.windows.size(), 4u);
  EXPECT_EQ(r.window_strides, 150u);
  EXPECT_EQ(r.window_start_stride.back(), 3u);
  EXPECT_NE(r.reduction.find("4 windows of 150 instead of 25"), std::string::npos) << r.reduction;
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const datasets::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// Issue 6, bad input: each case is a clear error, or a reduction that says so.
TEST(Lyapunov, BadInputGivesClearErrors) {
  const LyapunovOptions o;  // tracks 10 strides of 100 samples
  // Shorter than the fit ranges need: 1000 samples cannot track 1000 + exclude 100.
  const std::vector<double> ml = Ml(1);
  const std::vector<double> first_1000(ml.begin(), ml.begin() + 1000);
  const std::string short_error = ErrorOf([&] { ComputeLyapunov(first_1000, o); });
  EXPECT_NE(short_error.find("too short"), std::string::npos) << short_error;
  LyapunovOptions fixed = o;
  fixed.delay = 10;
  fixed.dim = 4;
  const std::string short_fixed = ErrorOf([&] { ComputeLyapunov(first_1000, fixed); });
  EXPECT_NE(short_fixed.find("too short"), std::string::npos) << short_fixed;
  // Constant series.
  const std::string constant = ErrorOf([&] { ComputeLyapunov(std::vector<double>(15000, 0.3), o); });
  EXPECT_NE(constant.find("constant"), std::string::npos) << constant;
  const std::string constant_windows = ErrorOf([&] {
    ComputeWindowedLyapunov(std::vector<double>(30 * 100, 0.3), 30, fixed, WindowOptions{});
  });
  EXPECT_NE(constant_windows.find("every window failed"), std::string::npos) << constant_windows;
  EXPECT_NE(constant_windows.find("constant"), std::string::npos) << constant_windows;
  // NaN inside the only window: no number, the cause named.
  std::vector<double> holed =
      testing::GaitLikeVelocity(30, 100, {0.01, 0.10, 0.01, 0.035}, 0.02, 0.002, 33);
  holed[1234] = std::nan("");
  const std::string nan_error = ErrorOf([&] { ComputeWindowedLyapunov(holed, 30, fixed, WindowOptions{}); });
  EXPECT_NE(nan_error.find("sample 1234 is not finite"), std::string::npos) << nan_error;
  // Too few strides for any window.
  const std::string few = ErrorOf([&] {
    ComputeWindowedLyapunov(std::vector<double>(10 * 100, 0.1), 10, fixed, WindowOptions{});
  });
  EXPECT_NE(few.find("10 strides, at least 20 needed"), std::string::npos) << few;
  // Samples that do not match the stride count.
  const std::string mismatch = ErrorOf([&] { ComputeWindowedLyapunov(holed, 31, fixed, WindowOptions{}); });
  EXPECT_NE(mismatch.find("3000 samples for 31 strides"), std::string::npos) << mismatch;
}

}  // namespace
}  // namespace ankletune::gait
