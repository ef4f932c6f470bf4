// Margins of stability on hand-built cycles whose minima and maxima are known.
#include "gait/mos.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "datasets/input_error.h"
#include "gait/com.h"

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

// A kept stride whose stance (strike to its toe-off) the CoP covers only
// in part is skipped; without a known toe-off nothing can be said.
TEST(Mos, PartlyCoveredStanceIsSkipped) {
  std::vector<double> t, cop, zero;
  for (int i = 0; i < 100; ++i) {
    t.push_back(0.01 * i);
    cop.push_back(i < 30 ? 0.1 : datasets::kNaN);  // 30 of the 61 stance samples
    zero.push_back(0.0);
  }
  Stride s = Kept(0.0, 1.0);
  s.toe_off_s = 0.6;
  const SideMargins partial = MarginsOfStability(t, cop, cop, zero, zero, zero, {s});
  EXPECT_TRUE(partial.ml_m.empty());
  EXPECT_EQ(partial.skipped, 1u);
  s.toe_off_s = 0.45;  // 30 of 46: 65 %, enough
  EXPECT_EQ(MarginsOfStability(t, cop, cop, zero, zero, zero, {s}).ml_m.size(), 1u);
  s.toe_off_s = datasets::kNaN;
  EXPECT_EQ(MarginsOfStability(t, cop, cop, zero, zero, zero, {s}).ml_m.size(), 1u);
}

// Per foot contact: the same hand-built stance as above, cut at the toe-off.
TEST(Mos, PerStepMarginsAndWhatTheyAreMadeOf) {
  std::vector<double> t, cop_ml, cop_ap, x_ml, x_ap, com_ml, com_ap;
  for (int i = 0; i < 200; ++i) {
    const double ti = 0.01 * i;
    const double phase = ti - std::floor(ti);
    t.push_back(ti);
    const bool loaded = phase < 0.595;  // samples 0..59 of each second
    cop_ml.push_back(loaded ? -0.10 : datasets::kNaN);
    cop_ap.push_back(loaded ? 0.5 : datasets::kNaN);
    x_ml.push_back(-0.06 * std::sin(M_PI * std::min(phase, 0.6) / 0.6));
    x_ap.push_back(0.5 - 0.2 * (1.0 - phase));
    com_ml.push_back(0.0);
    com_ap.push_back(0.25 + ti);
  }
  const datasets::Side L = datasets::Side::kLeft;
  // Contact 1: exactly the loaded samples. Contact 2: strike to 0.99 s
  // after, 60 of 100 samples loaded (just the default 60 %).
  const std::vector<FootContact> contacts = {{L, 0.0, 0.59}, {L, 1.0, 1.99}};
  const std::vector<StepMargin> m =
      MarginsPerStep(t, cop_ml, cop_ap, com_ml, com_ap, x_ml, x_ap, contacts);
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m[0].samples, 60u);
  EXPECT_NEAR(m[0].loaded_fraction, 1.0, kTolerance);
  EXPECT_EQ(m[1].samples, 100u);
  EXPECT_NEAR(m[1].loaded_fraction, 0.6, kTolerance);
  for (size_t k = 0; k < 2; ++k) {
    ASSERT_TRUE(m[k].skipped.empty()) << m[k].skipped;
    EXPECT_NEAR(m[k].ml_m, 0.04, 1e-9);
    EXPECT_NEAR(m[k].ap_m, 0.2, kTolerance);
    EXPECT_EQ(m[k].lateral_sign, -1.0);
    EXPECT_NEAR(m[k].ml_signed_m, 0.10, kTolerance);
    // At the strike sample: CoM (0, 0.25 + t), XcoM (0, 0.3), CoP (−0.1, 0.5).
    const double ts = static_cast<double>(k);
    EXPECT_NEAR(m[k].com_m[0], 0.0, kTolerance);
    EXPECT_NEAR(m[k].com_m[1], 0.25 + ts, kTolerance);
    EXPECT_NEAR(m[k].xcom_m[0], 0.0, kTolerance);
    EXPECT_NEAR(m[k].xcom_m[1], 0.3, kTolerance);
    EXPECT_NEAR(m[k].cop_m[0], -0.10, kTolerance);
    EXPECT_NEAR(m[k].cop_m[1], 0.5, kTolerance);
  }
  // Asking for 70 % of the contact loaded skips the second, saying why.
  const std::vector<StepMargin> strict =
      MarginsPerStep(t, cop_ml, cop_ap, com_ml, com_ap, x_ml, x_ap, contacts, 0.7);
  EXPECT_TRUE(strict[0].skipped.empty());
  EXPECT_NE(strict[1].skipped.find("60 %"), std::string::npos) << strict[1].skipped;
  EXPECT_TRUE(std::isnan(strict[1].ml_m));
  // A contact outside the record has no samples.
  const std::vector<StepMargin> outside =
      MarginsPerStep(t, cop_ml, cop_ap, com_ml, com_ap, x_ml, x_ap, {{L, 5.0, 5.6}});
  EXPECT_EQ(outside[0].samples, 0u);
  EXPECT_FALSE(outside[0].skipped.empty());
  EXPECT_THROW(MarginsPerStep(t, cop_ml, cop_ap, com_ml, com_ap, x_ml, x_ap, contacts, 0.0),
               datasets::InputError);
  EXPECT_THROW(MarginsPerStep(t, cop_ml, cop_ap, com_ml, {0.0}, x_ml, x_ap, contacts),
               datasets::InputError);
}

// A strike recorded at a sample's decimal stamp (C3D events, events.csv)
// opens the contact at that sample even where the clock's grid time lies a
// rounding step before it (8.37 + i/100 lies below the stamp for 132 of
// 300 samples):
// CoM and XcoM at strike are that sample's, not the next one's.
// Hof's treadmill MOS_AP by hand. A treadmill stance: CoM still at AP
// 0.10 m (v = 0 in the lab), l = 0.981 m so ω₀ = √(9.81 / 0.981) = √10, belt
// 1.0 m/s, CoP from 0.30 m (heel) back to 0.00 m (toe-off, the belt carries
// the foot back). The paper's XcoM_AP = 0.10 m: MOS_AP = max |CoP − XcoM| =
// 0.20 m at the strike. Hof's: XcoM_AP = 0.10 + 1.0 / √10 = 0.41623 m, and
// MOS_AP = 0.41623 m at toe-off.
TEST(MarginsPerStep, HofTreadmillFormAddsTheBeltSpeed) {
  std::vector<double> t, cop_ml, cop_ap, com_ml, com_ap, v_ap;
  for (int i = 0; i <= 30; ++i) {
    t.push_back(0.01 * i);
    cop_ml.push_back(-0.1);
    cop_ap.push_back(0.30 - 0.01 * i);
    com_ml.push_back(0.0);
    com_ap.push_back(0.10);
    v_ap.push_back(0.0);
  }
  const std::vector<double> x_ml = com_ml;
  const double l_m = 0.981, belt_m_per_s = 1.0;
  const std::vector<FootContact> contact = {{datasets::Side::kLeft, 0.0, 0.30}};
  const auto paper = MarginsPerStep(t, cop_ml, cop_ap, com_ml, com_ap, x_ml,
                                    ExtrapolatedComAp(com_ap, v_ap, l_m, XcomApForm::kPaper, belt_m_per_s),
                                    contact);
  const auto hof = MarginsPerStep(t, cop_ml, cop_ap, com_ml, com_ap, x_ml,
                                  ExtrapolatedComAp(com_ap, v_ap, l_m, XcomApForm::kTreadmill, belt_m_per_s),
                                  contact);
  ASSERT_EQ(paper.size(), 1u);
  ASSERT_EQ(hof.size(), 1u);
  EXPECT_NEAR(paper[0].ap_m, 0.20, 1e-12);
  EXPECT_NEAR(hof[0].ap_m, 0.10 + 1.0 / std::sqrt(10.0), 1e-12);
  EXPECT_NEAR(hof[0].xcom_m[1], 0.41622776601683794, 1e-12);
  // The ML margin does not depend on the AP form.
  EXPECT_DOUBLE_EQ(hof[0].ml_m, paper[0].ml_m);
  // A treadmill form needs a belt speed.
  EXPECT_THROW(ExtrapolatedComAp(com_ap, v_ap, l_m, XcomApForm::kTreadmill, 0.0), datasets::InputError);
  EXPECT_EQ(ParseXcomApForm("treadmill", "--mos-ap"), XcomApForm::kTreadmill);
  EXPECT_EQ(std::string(XcomApFormName(ParseXcomApForm("paper", "x"))), "paper");
  try {
    ParseXcomApForm("hof", "--mos-ap");
    FAIL();
  } catch (const datasets::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--mos-ap: 'hof', expected 'paper'"), std::string::npos) << e.what();
  }
}

TEST(MarginsPerStep, StrikeOnAGridPointIsThatSample) {
  std::vector<double> t, cop_ml, cop_ap, com_ml, com_ap, x_ml, x_ap;
  for (int i = 0; i < 300; ++i) {
    t.push_back(8.37 + i / 100.0);
    cop_ml.push_back(0.1);
    cop_ap.push_back(0.01 * i);
    com_ml.push_back(0.001 * i);
    com_ap.push_back(0.002 * i);
    x_ml.push_back(0.003 * i);
    x_ap.push_back(0.004 * i);
  }
  size_t checked_below = 0;
  for (int i = 0; i + 40 < 300; ++i) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f", (837.0 + i) / 100.0);
    const double strike = std::strtod(buf, nullptr);
    if (t[static_cast<size_t>(i)] < strike) ++checked_below;
    const std::vector<StepMargin> m = MarginsPerStep(
        t, cop_ml, cop_ap, com_ml, com_ap, x_ml, x_ap, {{datasets::Side::kLeft, strike, strike + 0.3}});
    ASSERT_EQ(m.size(), 1u);
    EXPECT_EQ(m[0].com_m[0], com_ml[static_cast<size_t>(i)]) << strike;
    EXPECT_EQ(m[0].xcom_m[1], x_ap[static_cast<size_t>(i)]) << strike;
    EXPECT_EQ(m[0].samples, 31u) << strike;  // strike to toe-off, both included
  }
  EXPECT_GT(checked_below, 0u);  // the clock does hold such grid times
}

}  // namespace
}  // namespace ankletune::gait
