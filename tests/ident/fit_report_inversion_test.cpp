// The LUT3 inversion-error grid of the fit report: a closed-form case (a
// plane S = a x + b q whose exact inverse LUT3 holds, then the same LUT3
// shifted by a known offset), and a real fit checked point by point against
// independent evaluations (the root satisfies S = M, the moment error agrees
// with dS/dx times the position error, node points reproduce LUT3's nodes,
// the synthetic sweep's true moment at the recovered position), plus the
// fit_report.json fields in file units.
#include "ident/fit_report_inversion.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "controllers/lut.h"
#include "datasets/atomic_file.h"
#include "datasets/units.h"
#include "ident/lut_io.h"
#include "tests/ident/lut_test_sweeps.h"

namespace ankletune::ident {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// S = a x + b q on x in [0, 0.02] m, q in [-0.3, 0.3] rad.
constexpr double kA_nm_per_m = 5000.0;
constexpr double kB_nm_per_rad = -40.0;
constexpr double kXMin_m = 0.0, kXMax_m = 0.02;
constexpr double kPlaneTolerance_nm = 1e-9;
// LUT3 holds floats: a position rounds to ~1e-9 m, its moment to ~1e-5 N·m.
constexpr double kFloatPosition_m = 2e-8;
constexpr double kFloatMoment_nm = 1e-4;

LutFitResult PlaneResult(double lut3_offset_m) {
  LutFitResult r;
  r.surface = BsplineSurface(8, 6, kXMin_m, kXMax_m, -0.3, 0.3);
  auto& c = r.surface.control_points();
  const double hx = r.surface.knot_step_x(), hy = r.surface.knot_step_y();
  // Control point (i, j) of a uniform cubic B-spline sits at the Greville
  // abscissa (x_min + (i - 1) h_x, y_min + (j - 1) h_y): linear data are
  // reproduced exactly.
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 6; ++j)
      c[i * 6 + j] = kA_nm_per_m * (kXMin_m + (i - 1) * hx) + kB_nm_per_rad * (-0.3 + (j - 1) * hy);
  // LUT3 over q in [-0.3, 0.3] and M in [-20, 110] N·m: part of it needs x
  // outside [0, 0.02] (M - b q outside [0, 100]).
  r.lut3.x = controllers::LutAxis{-0.3f, 0.1f, 7, 0};
  r.lut3.y = controllers::LutAxis{-20.0f, 10.0f, 14, 0};
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 14; ++j) {
      const double q = controllers::AxisNode(r.lut3.x, i), m = controllers::AxisNode(r.lut3.y, j);
      controllers::At(r.lut3, i, j) = static_cast<float>((m - kB_nm_per_rad * q) / kA_nm_per_m + lut3_offset_m);
    }
  return r;
}

TEST(InversionError, PlaneWithExactInverseHasNoError) {
  const LutFitResult r = PlaneResult(0.0);
  for (double x : {0.001, 0.0137}) for (double q : {-0.21, 0.05})
    ASSERT_NEAR(r.surface.Evaluate(x, q), kA_nm_per_m * x + kB_nm_per_rad * q, kPlaneTolerance_nm);
  const InversionErrorGrid g = EvaluateInversionError(r);
  ASSERT_EQ(g.n_angle, 13);
  ASSERT_EQ(g.n_moment, 27);
  EXPECT_NEAR(g.angle_step_rad, 0.05, 1e-7);
  EXPECT_NEAR(g.moment_step_nm, 5.0, 1e-6);
  int expected_in_range = 0, n_edge = 0;
  for (int i = 0; i < g.n_angle; ++i)
    for (int j = 0; j < g.n_moment; ++j) {
      const double q = static_cast<float>(g.angle_min_rad + i * g.angle_step_rad);
      const double m = static_cast<float>(g.moment_min_nm + j * g.moment_step_nm);
      const double x_exact = (m - kB_nm_per_rad * q) / kA_nm_per_m;
      const size_t k = static_cast<size_t>(i) * g.n_moment + j;
      // In range exactly where the closed-form root lies in the motor range;
      // a root on the edge may fall either side after float rounding, but
      // when it counts as in range it must be exact too.
      const bool edge = std::abs(x_exact - kXMin_m) < 1e-7 || std::abs(x_exact - kXMax_m) < 1e-7;
      const bool inside = x_exact > kXMin_m && x_exact < kXMax_m;
      n_edge += edge;
      if (!edge) {
        EXPECT_EQ(g.in_range[k] != 0, inside) << "q " << q << " M " << m;
      }
      expected_in_range += inside && !edge;
      // Cubic convolution reproduces a plane, so the recovered position is
      // the closed-form inverse everywhere (inside or not).
      EXPECT_NEAR(g.recovered_motor_position_m[k], x_exact, kFloatPosition_m);
      if (!g.in_range[k]) {
        EXPECT_TRUE(std::isnan(g.position_err_m[k]));
        EXPECT_TRUE(std::isnan(g.moment_err_nm[k]));
        continue;
      }
      EXPECT_NEAR(g.true_motor_position_m[k], x_exact, 1e-12) << "q " << q << " M " << m;
      EXPECT_NEAR(g.position_err_m[k], 0.0, kFloatPosition_m);
      EXPECT_NEAR(g.moment_err_nm[k], 0.0, kFloatMoment_nm);
    }
  EXPECT_GT(n_edge, 0);  // the grid has roots on both ends of the range
  EXPECT_GE(g.n_in_range, expected_in_range);
  EXPECT_LT(g.n_in_range, g.n_angle * g.n_moment);
  EXPECT_LT(g.max_abs_position_err_m, kFloatPosition_m);
}

TEST(InversionError, ShiftedInverseGivesTheShiftAndSlopeTimesShift) {
  constexpr double kOffset_m = 1e-4;
  const InversionErrorGrid g = EvaluateInversionError(PlaneResult(kOffset_m));
  ASSERT_GT(g.n_in_range, 100);
  for (size_t k = 0; k < g.in_range.size(); ++k) {
    if (!g.in_range[k]) continue;
    EXPECT_NEAR(g.position_err_m[k], kOffset_m, kFloatPosition_m);
    EXPECT_NEAR(g.moment_err_nm[k], kA_nm_per_m * kOffset_m, kFloatMoment_nm);
  }
  EXPECT_NEAR(g.max_abs_position_err_m, kOffset_m, kFloatPosition_m);
  EXPECT_NEAR(g.max_abs_moment_err_nm, kA_nm_per_m * kOffset_m, kFloatMoment_nm);
}

class FittedInversionError : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    LutFitOptions o;
    o.grid_x = 10;
    o.grid_y = 8;
    result_ = new LutFitResult(FitLut({testing::MakeSweep(testing::AcceptanceSweepOptions(6000, 5))}, o));
    grid_ = new InversionErrorGrid(EvaluateInversionError(*result_));
  }
  static void TearDownTestSuite() {
    delete grid_;
    delete result_;
  }
  static LutFitResult* result_;
  static InversionErrorGrid* grid_;
};
LutFitResult* FittedInversionError::result_ = nullptr;
InversionErrorGrid* FittedInversionError::grid_ = nullptr;

TEST_F(FittedInversionError, EachPointAgreesWithIndependentEvaluations) {
  constexpr double kRootTolerance_nm = 1e-6;
  // First order: moment error = dS/dx * position error; the second-order
  // term is below 2 % of it for the errors of a 10 x 8 table.
  constexpr double kLinearisationRel = 0.02;
  constexpr double kLinearisationAbs_nm = 1e-4;
  // The synthetic sweep: sigma 0.5 N·m noise, a 1 N·m hysteresis gap; the
  // mean surface stays within this of the truth where data are dense.
  constexpr double kTruthTolerance_nm = 2.5;
  const LutFitResult& r = *result_;
  const InversionErrorGrid& g = *grid_;
  ASSERT_EQ(g.n_angle, 2 * r.lut3.x.count - 1);
  ASSERT_EQ(g.n_moment, 2 * r.lut3.y.count - 1);
  ASSERT_GT(g.n_in_range, g.n_angle * g.n_moment / 3);
  double max_moment = 0.0;
  int n_truth_checked = 0;
  for (int i = 0; i < g.n_angle; ++i) {
    for (int j = 0; j < g.n_moment; ++j) {
      const size_t k = static_cast<size_t>(i) * g.n_moment + j;
      const double q = static_cast<float>(g.angle_min_rad + i * g.angle_step_rad);
      const double m = static_cast<float>(g.moment_min_nm + j * g.moment_step_nm);
      if (i % 2 == 0 && j % 2 == 0) {
        // A node: cubic convolution returns the node value itself.
        EXPECT_NEAR(g.recovered_motor_position_m[k], controllers::At(r.lut3, i / 2, j / 2), kFloatPosition_m);
      }
      if (!g.in_range[k]) continue;
      const double x_t = g.true_motor_position_m[k], x_r = g.recovered_motor_position_m[k];
      EXPECT_GE(x_t, r.surface.x_min());
      EXPECT_LE(x_t, r.surface.x_max());
      EXPECT_NEAR(r.surface.Evaluate(x_t, q), m, kRootTolerance_nm);
      EXPECT_DOUBLE_EQ(g.position_err_m[k], x_r - x_t);
      const double slope = r.surface.DerivativeX(x_t, q);
      EXPECT_NEAR(g.moment_err_nm[k], slope * g.position_err_m[k],
                  kLinearisationRel * std::abs(g.moment_err_nm[k]) + kLinearisationAbs_nm);
      // Against the sweep's truth only where LUT1 says data were nearby.
      const int ix = static_cast<int>(std::lround((x_t - double{r.lut1.x.min}) / double{r.lut1.x.step}));
      const int iy = static_cast<int>(std::lround((q - double{r.lut1.y.min}) / double{r.lut1.y.step}));
      if (r.lut1_covered.at(static_cast<size_t>(ix) * r.lut1.y.count + iy)) {
        ++n_truth_checked;
        EXPECT_NEAR(testing::TruthMoment(x_r, q), m + g.moment_err_nm[k],
                    kTruthTolerance_nm + std::abs(g.moment_err_nm[k]));
      }
      max_moment = std::max(max_moment, std::abs(g.moment_err_nm[k]));
    }
  }
  EXPECT_GT(n_truth_checked, 20);
  EXPECT_DOUBLE_EQ(g.max_abs_moment_err_nm, max_moment);
  // The grid holds every point the fit's round trip checks (nodes and cell
  // centres), so its maximum is at least the fit's.
  EXPECT_GE(g.max_abs_moment_err_nm, r.report.inversion_max_err_nm - kFloatMoment_nm);
}

TEST_F(FittedInversionError, FitReportCarriesTheGridInFileUnits) {
  constexpr double kRel = 1e-12;
  const json rep = json::parse(FormatFitReportJson(*result_));
  ASSERT_TRUE(rep.contains("inversion_error"));
  const json& e = rep["inversion_error"];
  const InversionErrorGrid& g = *grid_;
  EXPECT_EQ(e["ankle_angle_deg"]["count"].get<int>(), g.n_angle);
  EXPECT_EQ(e["moment_nm"]["count"].get<int>(), g.n_moment);
  EXPECT_NEAR(e["ankle_angle_deg"]["step"].get<double>(), datasets::units::RadToDeg(g.angle_step_rad), 1e-9);
  EXPECT_NEAR(e["moment_nm"]["min"].get<double>(), g.moment_min_nm, 1e-12);
  const size_t n = static_cast<size_t>(g.n_angle) * g.n_moment;
  for (const char* f : {"recovered_motor_position_mm", "true_motor_position_mm", "position_err_mm", "moment_err_nm", "in_range"})
    ASSERT_EQ(e[f].size(), n) << f;
  for (size_t k = 0; k < n; ++k) {
    EXPECT_EQ(e["in_range"][k].get<bool>(), g.in_range[k] != 0);
    EXPECT_NEAR(e["recovered_motor_position_mm"][k].get<double>(), 1e3 * g.recovered_motor_position_m[k],
                kRel * 1e3 + 1e-12);
    if (!g.in_range[k]) {
      EXPECT_TRUE(e["position_err_mm"][k].is_null());
      EXPECT_TRUE(e["true_motor_position_mm"][k].is_null());
      continue;
    }
    EXPECT_NEAR(e["position_err_mm"][k].get<double>(), 1e3 * g.position_err_m[k], 1e-12);
    EXPECT_NEAR(e["moment_err_nm"][k].get<double>(), g.moment_err_nm[k], 1e-12);
  }
  EXPECT_NEAR(e["max_abs_position_err_mm"].get<double>(), 1e3 * g.max_abs_position_err_m, 1e-12);
}

}  // namespace
}  // namespace ankletune::ident
