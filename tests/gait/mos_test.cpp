// Margins of stability on hand-built cycles whose minima and maxima are known.
#include "gait/mos.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-12;

Stride Kept(double a, double b) {
  Stride s;
  s.start_s = a;
  s.end_s = b;
  s.kept = true;
  return s;
}

TEST(Mos, MinimumMlMaximumApAndSignedAtStrike) {
  // Two 1 s cycles at 100 Hz; the foot is loaded for the first 60 %.
  std::vector<double> t, cop_ml, cop_ap, x_ml, x_ap, com_ml;
  for (int i = 0; i < 200; ++i) {
    const double ti = 0.01 * i;
    const double phase = ti - std::floor(ti);
    t.push_back(ti);
    const bool loaded = phase < 0.6;
    // Foot at x = −0.10 (on the −x side of the CoM at 0); XcoM swings
    // towards it: gap |CoP − XcoM| = 0.10 − 0.06·sin(π phase/0.6), min 0.04
    // at mid-stance. AP: CoP − XcoM = 0.2·(1 − phase), max 0.2 at strike.
    cop_ml.push_back(loaded ? -0.10 : datasets::kNaN);
    cop_ap.push_back(loaded ? 0.5 : datasets::kNaN);
    x_ml.push_back(-0.06 * std::sin(M_PI * std::min(phase, 0.6) / 0.6));
    x_ap.push_back(0.5 - 0.2 * (1.0 - phase));
    com_ml.push_back(0.0);
  }
  const SideMargins m = MarginsOfStability(t, cop_ml, cop_ap, x_ml, x_ap, com_ml,
                                           {Kept(0.0, 1.0), Kept(1.0, 2.0)});
  ASSERT_EQ(m.ml_m.size(), 2u);
  EXPECT_EQ(m.lateral_sign, -1.0);
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(m.ml_m[k], 0.04, 1e-9);   // sample at phase 0.30 hits sin = 1
    EXPECT_NEAR(m.ap_m[k], 0.2, kTolerance);
    // At strike XcoM_ML = 0: signed = −1 · (−0.10 − 0) = +0.10 (inside).
    EXPECT_NEAR(m.ml_signed_m[k], 0.10, kTolerance);
  }
}

TEST(Mos, UnloadedCycleIsSkippedAndExcludedStridesIgnored) {
  std::vector<double> t, nan_v, zero;
  for (int i = 0; i < 100; ++i) {
    t.push_back(0.01 * i);
    nan_v.push_back(datasets::kNaN);
    zero.push_back(0.0);
  }
  Stride excluded = Kept(0.0, 0.5);
  excluded.kept = false;
  const SideMargins m = MarginsOfStability(t, nan_v, nan_v, zero, zero, zero,
                                           {excluded, Kept(0.5, 1.0)});
  EXPECT_TRUE(m.ml_m.empty());
  EXPECT_EQ(m.skipped, 1u);
  EXPECT_THROW(MarginsOfStability(t, zero, zero, zero, zero, {0.0}, {}), datasets::InputError);
}

}  // namespace
}  // namespace ankletune::gait
