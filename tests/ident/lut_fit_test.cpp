// Acceptance of the LUT fit (issue 4) on synthetic sweeps with a known truth
// (controllers::SeaAnkleMoment and its closed-form inverses): accuracy,
// robustness against plain least squares, inversion round trip, standard
// error coverage, hysteresis, monotonicity, device/host agreement, bad input.
#include "ident/lut_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "controllers/lut.h"
#include "controllers/sea_geometry.h"
#include "datasets/input_error.h"
#include "tests/ident/lut_test_sweeps.h"

namespace ankletune::ident {
namespace {

using controllers::AxisNode;
using controllers::Interpolation;
using testing::AcceptanceSweepOptions;
using testing::MakeSweep;
using testing::TruthMoment;

constexpr size_t kSamples = 30000;
constexpr uint64_t kSeed = 21;
constexpr double kMaxTruthRmsNm = 0.3;       // issue 4 acceptance
constexpr double kMinRobustGain = 2.0;       // vs plain least squares
constexpr double kMaxRoundTripNm = 0.05;     // issue 4 acceptance
constexpr double kMinSeCoverage = 0.90;      // issue 4 acceptance
constexpr double kSeInterval = 1.96;         // 95 % normal interval
constexpr double kGapToleranceNm = 0.1;
constexpr double kNodeFloatToleranceNm = 1e-4;  // float rounding of ~100 N·m
constexpr double kDeviceInterpToleranceNm = 0.005;  // Keys cubic vs the spline between nodes

double Node(const controllers::LutAxis& a, int i) { return static_cast<double>(AxisNode(a, i)); }

// RMS of LUT1 - truth over the covered nodes.
double TruthRms(const LutFitResult& r) {
  double sse = 0.0;
  size_t n = 0;
  for (int i = 0; i < r.lut1.x.count; ++i)
    for (int j = 0; j < r.lut1.y.count; ++j) {
      const size_t k = static_cast<size_t>(i) * r.lut1.y.count + j;
      if (!r.lut1_covered[k]) continue;
      const double e = static_cast<double>(r.lut1.values[k]) - TruthMoment(Node(r.lut1.x, i), Node(r.lut1.y, j));
      sse += e * e;
      ++n;
    }
  return std::sqrt(sse / static_cast<double>(n));
}

class LutFitAcceptance : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    sweep_ = new datasets::CalibrationSweep(MakeSweep(AcceptanceSweepOptions(kSamples, kSeed)));
    LutFitOptions o;
    huber_ = new LutFitResult(FitLut({*sweep_}, o));
  }
  static void TearDownTestSuite() {
    delete huber_;
    delete sweep_;
  }
  static datasets::CalibrationSweep* sweep_;
  static LutFitResult* huber_;
};
datasets::CalibrationSweep* LutFitAcceptance::sweep_ = nullptr;
LutFitResult* LutFitAcceptance::huber_ = nullptr;

TEST_F(LutFitAcceptance, RobustFitMeetsTruthRmsAndBeatsLeastSquaresTwofold) {
  const double robust = TruthRms(*huber_);
  LutFitOptions o;
  o.robust = RobustLoss::kNone;
  const double plain = TruthRms(FitLut({*sweep_}, o));
  o.robust = RobustLoss::kCauchy;
  const double cauchy = TruthRms(FitLut({*sweep_}, o));
  RecordProperty("truth_rms_huber_nm", std::to_string(robust));
  RecordProperty("truth_rms_none_nm", std::to_string(plain));
  RecordProperty("truth_rms_cauchy_nm", std::to_string(cauchy));
  std::printf("truth RMS over covered nodes: huber %.4f, cauchy %.4f, least squares %.4f N·m\n",
              robust, cauchy, plain);
  EXPECT_LE(robust, kMaxTruthRmsNm);
  EXPECT_LE(cauchy, kMaxTruthRmsNm);
  EXPECT_LE(kMinRobustGain * robust, plain);
  EXPECT_LE(kMinRobustGain * cauchy, plain);
}

TEST_F(LutFitAcceptance, ReportCountsOutliersNoiseAndCv) {
  const LutFitReport& p = huber_->report;
  EXPECT_EQ(p.n_samples, kSamples);
  EXPECT_EQ(p.n_nan_rows, 0u);
  // 3 % outliers of 20 N·m are all beyond 3.5 robust scales; Gaussian noise
  // adds ~0.05 %.
  EXPECT_NEAR(static_cast<double>(p.n_outliers) / kSamples, 0.03, 0.004);
  EXPECT_NEAR(p.rms_nm, 0.5, 0.05);
  EXPECT_NEAR(p.cv_rms_nm, 0.5, 0.06);
  ASSERT_EQ(p.cv_curve.size(), LutFitOptions{}.smoothness_weights.size());
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : p.cv_curve) best = std::min(best, c.cv_rms_nm);
  bool chosen_is_best = false;
  for (const auto& c : p.cv_curve)
    if (c.smoothness_weight == p.smoothness_weight) chosen_is_best = c.cv_rms_nm == best;
  EXPECT_TRUE(chosen_is_best);
}

TEST_F(LutFitAcceptance, HysteresisGapRecovered) {
  const LutFitReport& p = huber_->report;
  ASSERT_TRUE(p.has_branches);
  EXPECT_NEAR(p.hysteresis_gap_nm, 1.0, kGapToleranceNm);
  ASSERT_EQ(huber_->branches.size(), 2u);
  // The exported mean lies between the branches.
  const double x = 0.002, q = 0.0;
  EXPECT_NEAR(huber_->surface.Evaluate(x, q),
              0.5 * (huber_->branches[0].Evaluate(x, q) + huber_->branches[1].Evaluate(x, q)), 1e-9);
}

TEST_F(LutFitAcceptance, MonotoneInMotorPositionWithTrueMinimumSlope) {
  const controllers::SeaGeometry g;
  // dM/dx = k r cos q, smallest at the angle farthest from 0 that has data.
  double truth_min = std::numeric_limits<double>::infinity();
  const LutFitResult& r = *huber_;
  for (int i = 0; i < r.lut1.x.count; ++i)
    for (int j = 0; j < r.lut1.y.count; ++j)
      if (r.lut1_covered[static_cast<size_t>(i) * r.lut1.y.count + j])
        truth_min = std::min(truth_min, static_cast<double>(g.spring_stiffness_n_per_m) *
                                            static_cast<double>(g.lever_arm_m) * std::cos(Node(r.lut1.y, j)));
  EXPECT_GT(r.report.min_dM_dx_nm_per_m, 0.0);
  EXPECT_NEAR(r.report.min_dM_dx_nm_per_m, truth_min, 0.05 * truth_min);
  for (int j = 0; j < r.lut1.y.count; ++j)
    for (int i = 0; i + 1 < r.lut1.x.count; ++i)
      EXPECT_GT(r.lut1.values[(i + 1) * r.lut1.y.count + j], r.lut1.values[i * r.lut1.y.count + j]);
}

TEST_F(LutFitAcceptance, StandardErrorsCoverTheTrueError) {
  const LutFitResult& r = *huber_;
  size_t covered = 0, hit = 0;
  for (int i = 0; i < r.lut1.x.count; ++i)
    for (int j = 0; j < r.lut1.y.count; ++j) {
      const size_t k = static_cast<size_t>(i) * r.lut1.y.count + j;
      if (!r.lut1_covered[k]) continue;
      ++covered;
      const double e = static_cast<double>(r.lut1.values[k]) - TruthMoment(Node(r.lut1.x, i), Node(r.lut1.y, j));
      ASSERT_GT(r.lut1_std_err_nm[k], 0.0f);
      hit += std::abs(e) <= kSeInterval * static_cast<double>(r.lut1_std_err_nm[k]);
    }
  const double fraction = static_cast<double>(hit) / static_cast<double>(covered);
  std::printf("standard errors: %.1f %% of %zu covered cells within %.2f SE of the truth\n",
              100.0 * fraction, covered, kSeInterval);
  EXPECT_GE(fraction, kMinSeCoverage);
  // Uncovered corners exist (uneven coverage) and are flagged.
  EXPECT_LT(covered, static_cast<size_t>(r.lut1.x.count) * r.lut1.y.count);
}

TEST_F(LutFitAcceptance, InversionRoundTripAndClosedFormInverses) {
  const LutFitResult& r = *huber_;
  EXPECT_LE(r.report.inversion_max_err_nm, kMaxRoundTripNm);
  const controllers::SeaGeometry g;
  // Independent round trip at random (q, M) inside the in-range LUT3 cells,
  // through the device's cubic interpolation.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int nq = r.lut3.x.count, nm = r.lut3.y.count;
  double worst = 0.0, truth_sse = 0.0;
  int checked = 0;
  for (int k = 0; k < 2000; ++k) {
    const int i = static_cast<int>(u(rng) * (nq - 1)), j = static_cast<int>(u(rng) * (nm - 1));
    if (r.lut3_extrapolated[i * nm + j] || r.lut3_extrapolated[(i + 1) * nm + j] ||
        r.lut3_extrapolated[i * nm + j + 1] || r.lut3_extrapolated[(i + 1) * nm + j + 1])
      continue;
    const float q = static_cast<float>(Node(r.lut3.x, i) + u(rng) * static_cast<double>(r.lut3.x.step));
    const float m = static_cast<float>(Node(r.lut3.y, j) + u(rng) * static_cast<double>(r.lut3.y.step));
    const auto x = controllers::Evaluate(r.lut3, q, m, Interpolation::kCubic);
    ASSERT_FALSE(x.out_of_range);
    worst = std::max(worst, std::abs(r.surface.Evaluate(static_cast<double>(x.value), static_cast<double>(q)) -
                                     static_cast<double>(m)));
    // Against the truth's closed-form inverse, as a moment error.
    const double x_true = static_cast<double>(controllers::SeaMotorPositionFor(g, q, m));
    const double slope = static_cast<double>(g.spring_stiffness_n_per_m * g.lever_arm_m) * std::cos(static_cast<double>(q));
    truth_sse += std::pow((static_cast<double>(x.value) - x_true) * slope, 2);
    ++checked;
  }
  ASSERT_GT(checked, 500);
  EXPECT_LE(worst, kMaxRoundTripNm);
  // LUT3 region includes extrapolated corners; in-range cells track the truth
  // about as well as LUT1 does.
  EXPECT_LE(std::sqrt(truth_sse / checked), 2.0 * kMaxTruthRmsNm);

  // LUT2 against q_u = asin((x0 - x) / r) where the root lies in the domain.
  int lut2_checked = 0;
  for (int i = 0; i < r.lut2.x.count; ++i) {
    if (r.lut2_extrapolated[i]) continue;
    const double x = Node(r.lut2.x, i);
    const double q_true = static_cast<double>(controllers::SeaUnloadedAngle(g, static_cast<float>(x)));
    const double stiffness = static_cast<double>(g.spring_stiffness_n_per_m) * std::pow(static_cast<double>(g.lever_arm_m), 2);
    EXPECT_NEAR(static_cast<double>(r.lut2.values[i]), q_true, 2.0 * kMaxTruthRmsNm / stiffness) << x;
    ++lut2_checked;
  }
  EXPECT_GT(lut2_checked, r.lut2.x.count / 2);
  EXPECT_LE(r.report.lut2_max_err_nm, 1e-3);
}

TEST_F(LutFitAcceptance, DeviceEvaluatesWhatTheHostFitted) {
  const LutFitResult& r = *huber_;
  for (int i = 0; i < r.lut1.x.count; ++i)
    for (int j = 0; j < r.lut1.y.count; ++j) {
      const auto d = controllers::Evaluate(r.lut1, AxisNode(r.lut1.x, i), AxisNode(r.lut1.y, j), Interpolation::kCubic);
      EXPECT_NEAR(static_cast<double>(d.value), r.surface.Evaluate(Node(r.lut1.x, i), Node(r.lut1.y, j)),
                  kNodeFloatToleranceNm);
    }
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> ux(Node(r.lut1.x, 0), Node(r.lut1.x, r.lut1.x.count - 1));
  std::uniform_real_distribution<double> uq(Node(r.lut1.y, 0), Node(r.lut1.y, r.lut1.y.count - 1));
  double worst_cubic = 0.0, worst_linear = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const float x = static_cast<float>(ux(rng)), q = static_cast<float>(uq(rng));
    const double host = r.surface.Evaluate(static_cast<double>(x), static_cast<double>(q));
    worst_cubic = std::max(worst_cubic, std::abs(static_cast<double>(controllers::Evaluate(r.lut1, x, q, Interpolation::kCubic).value) - host));
    worst_linear = std::max(worst_linear, std::abs(static_cast<double>(controllers::Evaluate(r.lut1, x, q, Interpolation::kLinear).value) - host));
  }
  std::printf("device vs host LUT1: max |cubic - S| %.4g N·m, max |linear - S| %.4g N·m\n",
              worst_cubic, worst_linear);
  EXPECT_LE(worst_cubic, kDeviceInterpToleranceNm);
}

TEST(LutFit, NanRowsAreSkippedAndCounted) {
  auto o = AcceptanceSweepOptions(8000, 4);
  datasets::CalibrationSweep s = MakeSweep(o);
  for (size_t i = 100; i < 8000; i += 80) s.moment_nm[i] = std::numeric_limits<double>::quiet_NaN();
  s.ankle_angle_rad[7] = std::numeric_limits<double>::quiet_NaN();
  LutFitOptions f;
  f.grid_x = f.grid_y = 12;
  const LutFitResult r = FitLut({s}, f);
  EXPECT_EQ(r.report.n_nan_rows, 100u);
  EXPECT_EQ(r.report.n_samples, 8000u - 100u);
  EXPECT_LE(TruthRms(r), kMaxTruthRmsNm);
}

TEST(LutFit, BranchesInferredFromMotionWithoutBranchColumn) {
  auto o = AcceptanceSweepOptions(12000, 5);
  o.hysteresis_gap_nm = 3.0;
  o.label_branches = false;
  LutFitOptions f;
  f.grid_x = f.grid_y = 12;
  const LutFitResult r = FitLut({MakeSweep(o)}, f);
  ASSERT_TRUE(r.report.has_branches);
  EXPECT_NEAR(r.report.hysteresis_gap_nm, 3.0, 2.0 * kGapToleranceNm);
  EXPECT_LE(TruthRms(r), kMaxTruthRmsNm);
}

TEST(LutFit, SeveralSweepsArePooled) {
  auto o = AcceptanceSweepOptions(5000, 6);
  const auto a = MakeSweep(o);
  o.seed = 7;
  const auto b = MakeSweep(o);
  LutFitOptions f;
  f.grid_x = f.grid_y = 12;
  const LutFitResult r = FitLut({a, b}, f);
  EXPECT_EQ(r.report.n_samples, 10000u);
  EXPECT_EQ(r.inputs.size(), 2u);
}

std::string ErrorOf(const std::vector<datasets::CalibrationSweep>& sweeps, const LutFitOptions& o) {
  try {
    FitLut(sweeps, o);
  } catch (const datasets::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LutFit, TooFewSamplesForTheGrid) {
  const std::string e = ErrorOf({MakeSweep(AcceptanceSweepOptions(800, 1))}, LutFitOptions{});
  EXPECT_NE(e.find("too few samples for the grid"), std::string::npos) << e;
  EXPECT_NE(e.find("800 valid samples"), std::string::npos) << e;
}

TEST(LutFit, ZeroWidthDomain) {
  auto s = MakeSweep(AcceptanceSweepOptions(3000, 1));
  for (auto& x : s.motor_position_m) x = 0.002;
  LutFitOptions f;
  f.grid_x = f.grid_y = 8;
  const std::string e = ErrorOf({s}, f);
  EXPECT_NE(e.find("motor position domain has zero width"), std::string::npos) << e;
}

TEST(LutFit, NonMonotoneDataAreRejected) {
  // Moment falling with motor travel (e.g. a sign flipped at the bench).
  auto o = AcceptanceSweepOptions(6000, 2);
  o.outlier_fraction = 0.0;
  auto s = datasets::synth::GenerateSweep([](double x, double q) { return TruthMoment(-x, q); }, o);
  LutFitOptions f;
  f.grid_x = f.grid_y = 10;
  const std::string e = ErrorOf({s}, f);
  EXPECT_NE(e.find("non-monotone in motor position"), std::string::npos) << e;
}

TEST(LutFit, InvalidOptionsAreInputErrors) {
  LutFitOptions f;
  f.grid_x = 40;
  const std::string e = ErrorOf({MakeSweep(AcceptanceSweepOptions(3000, 1))}, f);
  EXPECT_NE(e.find("grid 40x24 out of range"), std::string::npos) << e;
}

}  // namespace
}  // namespace ankletune::ident
