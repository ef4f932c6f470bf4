// The surface fit core: exact recovery of a polynomial the penalty does not
// touch, the monotonicity penalty holding dS/dx >= 0 against data that fall
// in x, the robust scale recovering the noise sigma, and the CV choosing an
// interior smoothness weight.
#include "ident/lut_surface_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ankletune::ident {
namespace {

constexpr double kExactTolerance = 1e-6;
constexpr double kMinSlopeTolerance = 1e-2;  // of a unit slope

struct Data {
  std::vector<double> x, y, m;
};

template <typename F>
Data Sample(F f, size_t n, double sigma, uint64_t seed) {
  Data d;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, sigma);
  for (size_t i = 0; i < n; ++i) {
    const double x = u(rng), y = u(rng);
    d.x.push_back(x);
    d.y.push_back(y);
    d.m.push_back(f(x, y) + (sigma > 0.0 ? g(rng) : 0.0));
  }
  return d;
}

SurfaceFitOptions UnitSquare(int n) {
  SurfaceFitOptions o;
  o.nx = o.ny = n;
  o.x_min = o.y_min = 0.0;
  o.x_max = o.y_max = 1.0;
  return o;
}

// A biquadratic lies in the null space of the third-difference penalty and
// in the spline space: noise-free data are fitted exactly whatever lambda.
TEST(SurfaceFit, RecoversBiquadraticExactly) {
  auto f = [](double x, double y) { return 2.0 + 30.0 * x + 4.0 * y - 5.0 * x * x + 3.0 * x * y * y; };
  const Data d = Sample(f, 4000, 0.0, 1);
  SurfaceFitOptions o = UnitSquare(8);
  o.loss = RobustLoss::kNone;
  o.fixed_smoothness_weight = 10.0;
  const SurfaceFitResult r = FitSurface(d.x, d.y, d.m, o, {});
  for (double x : {0.0, 0.3, 0.77, 1.0})
    for (double y : {0.0, 0.5, 1.0}) EXPECT_NEAR(r.surface.Evaluate(x, y), f(x, y), kExactTolerance);
}

TEST(SurfaceFit, MonotonicityPenaltyHoldsAgainstFallingData) {
  // Unit slope with a narrow dip whose slope reaches about -2.
  auto f = [](double x, double y) {
    return x - 0.25 * std::exp(-std::pow((x - 0.5) / 0.08, 2)) * (1.0 + y);
  };
  const Data d = Sample(f, 20000, 0.0, 2);
  SurfaceFitOptions o = UnitSquare(16);
  o.loss = RobustLoss::kNone;
  o.fixed_smoothness_weight = 1e-4;
  auto min_slope = [](const BsplineSurface& s) {
    double lo = 1e9;
    for (int i = 0; i <= 100; ++i)
      for (int j = 0; j <= 10; ++j) lo = std::min(lo, s.DerivativeX(i / 100.0, j / 10.0));
    return lo;
  };
  o.enforce_monotone_x = false;
  const SurfaceFitResult free_fit = FitSurface(d.x, d.y, d.m, o, {});
  EXPECT_LT(min_slope(free_fit.surface), -0.5);
  o.enforce_monotone_x = true;
  const SurfaceFitResult mono = FitSurface(d.x, d.y, d.m, o, {});
  EXPECT_GE(min_slope(mono.surface), -kMinSlopeTolerance);
  EXPECT_LT(min_slope(mono.unconstrained), -0.5);  // the data really fall
  // Control-point forward differences are what the penalty constrains.
  const auto& c = mono.surface.control_points();
  for (int i = 0; i + 1 < o.nx; ++i)
    for (int j = 0; j < o.ny; ++j) EXPECT_GE(c[(i + 1) * o.ny + j] - c[i * o.ny + j], -1e-3);
}

TEST(SurfaceFit, RobustScaleOutliersAndInteriorCvMinimum) {
  auto f = [](double x, double y) { return 50.0 * x + 10.0 * std::sin(3.0 * y) * x; };
  Data d = Sample(f, 20000, 0.5, 3);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  size_t planted = 0;
  for (double& m : d.m)
    if (u(rng) < 0.05) {
      m += u(rng) < 0.5 ? 20.0 : -20.0;
      ++planted;
    }
  SurfaceFitOptions o = UnitSquare(12);
  const SurfaceFitResult r = FitSurface(d.x, d.y, d.m, o, {{0.5, 0.5}});
  // 1.4826 MAD under contamination p: the median of |r| is the sigma * t
  // with P(|Z| < t) = 0.5 / (1 - p) (outliers all beyond it).
  const double p = static_cast<double>(planted) / static_cast<double>(d.m.size());
  double lo = 0.0, hi = 3.0;
  for (int it = 0; it < 100; ++it) {
    const double mid = 0.5 * (lo + hi);
    (std::erf(mid / std::sqrt(2.0)) < 0.5 / (1.0 - p) ? lo : hi) = mid;
  }
  EXPECT_NEAR(r.robust_scale_nm, 1.4826 * 0.5 * lo, 0.01);
  EXPECT_NEAR(static_cast<double>(r.n_outliers), static_cast<double>(planted), 0.05 * planted);
  EXPECT_NEAR(r.rms_inlier_nm, 0.5, 0.03);
  ASSERT_EQ(r.cv_curve.size(), o.smoothness_weights.size());
  // Neither the least nor the most smoothing wins.
  EXPECT_GT(r.smoothness_weight, o.smoothness_weights.front());
  EXPECT_LT(r.smoothness_weight, o.smoothness_weights.back());
  ASSERT_EQ(r.std_err_nm.size(), 1u);
  EXPECT_GT(r.std_err_nm[0], 0.0);
  EXPECT_LT(r.std_err_nm[0], 0.1);
  EXPECT_NEAR(r.surface.Evaluate(0.5, 0.5), f(0.5, 0.5), 4.0 * r.std_err_nm[0]);
}

TEST(SurfaceFit, RejectsBadOptions) {
  SurfaceFitOptions o = UnitSquare(8);
  o.penalty_order = 4;
  std::string e;
  EXPECT_FALSE(o.IsValid(&e));
  EXPECT_NE(e.find("penalty_order"), std::string::npos);
  const Data d = Sample([](double x, double) { return x; }, 100, 0.0, 1);
  EXPECT_THROW(FitSurface(d.x, d.y, d.m, UnitSquare(12), {}), std::invalid_argument);
}

}  // namespace
}  // namespace ankletune::ident
