// The regression model of the search (tuning/quadratic_model.h) against
// closed forms: a cubic polynomial sampled without noise is reproduced
// exactly by the cubic fit (value and gradient at points not sampled),
// the quadratic fit of a curved valley puts its minimiser off the valley
// floor by the amount the projection of d1·d0² predicts, and Schwarz's
// criterion picks the model the data come from (cubic or quadratic,
// diagonal or full Hessian).
#include "tuning/quadratic_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace ankletune::tuning {
namespace {

using Vec = std::vector<double>;

// p(u) = 1 + 0.5 d0 − 2 d1 + 3 d0² + d0 d1 + 4 d1² + 5 d0³ − 7 d0² d1 + 2 d0 d1² − d1³,
// d = u − (0.4, 0.6).
double Cubic(const Vec& u) {
  const double a = u[0] - 0.4, b = u[1] - 0.6;
  return 1 + 0.5 * a - 2 * b + 3 * a * a + a * b + 4 * b * b + 5 * a * a * a - 7 * a * a * b +
         2 * a * b * b - b * b * b;
}
Vec CubicGradient(const Vec& u) {
  const double a = u[0] - 0.4, b = u[1] - 0.6;
  return {0.5 + 6 * a + b + 15 * a * a - 14 * a * b + 2 * b * b,
          -2 + a + 8 * b - 7 * a * a + 4 * a * b - 3 * b * b};
}

std::vector<Vec> UniformPoints(int count, const Vec& center, double half_width, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(-half_width, half_width);
  std::vector<Vec> pts;
  for (int k = 0; k < count; ++k) {
    Vec u = center;
    for (double& v : u) v += uni(rng);
    pts.push_back(u);
  }
  return pts;
}

TEST(QuadraticModelTest, CubicFitReproducesACubicPolynomial) {
  const Vec center{0.5, 0.5};
  const std::vector<Vec> pts = UniformPoints(30, center, 0.3, 1);
  Vec values;
  for (const Vec& u : pts) values.push_back(Cubic(u));
  QuadraticModel m;
  ASSERT_TRUE(m.Fit(pts, values, center, 0.1, 1e-12, QuadraticModel::Terms::kCubic));
  EXPECT_TRUE(m.cubic());
  for (const Vec& u : UniformPoints(10, center, 0.25, 2)) {
    EXPECT_NEAR(m.Value(u), Cubic(u), 1e-7);
    const Vec g = m.Gradient(u), want = CubicGradient(u);
    EXPECT_NEAR(g[0], want[0], 1e-6);
    EXPECT_NEAR(g[1], want[1], 1e-6);
  }
  // The quadratic alone cannot: its error at the same points is of the
  // cubic terms' size.
  QuadraticModel q;
  ASSERT_TRUE(q.Fit(pts, values, center, 0.1, 1e-12));
  double worst = 0.0;
  for (const Vec& u : UniformPoints(10, center, 0.25, 2)) {
    worst = std::max(worst, std::abs(q.Value(u) - Cubic(u)));
  }
  EXPECT_GT(worst, 1e-3);
}

TEST(QuadraticModelTest, CubicNeedsItsCoefficientsWorthOfPoints) {
  const Vec center{0.5, 0.5};
  // 2 variables: 6 quadratic + 4 cubic coefficients.
  EXPECT_EQ(QuadraticModel::CubicTermCount(2), 4);
  EXPECT_EQ(QuadraticModel::CubicTermCount(3), 10);
  EXPECT_EQ(QuadraticModel::CubicTermCount(5), 35);
  const std::vector<Vec> pts = UniformPoints(9, center, 0.3, 3);
  Vec values;
  for (const Vec& u : pts) values.push_back(Cubic(u));
  QuadraticModel m;
  EXPECT_FALSE(m.Fit(pts, values, center, 0.1, 1e-12, QuadraticModel::Terms::kCubic));
}

// g = (u0 − .6)² + 6 (u1 − .45 − 2 (u0 − .6)²)² sampled without noise on the
// product grid u0 = .6 + s {−1, −½, 0, ½, 1}, u1 = .45 + the same, with a kernel
// wide enough to weigh the points alike. On it d1 (d0² − E[d0²]) is orthogonal
// to every quadratic monomial, so the quadratic's least-squares fit absorbs
// −24 d1 d0² as −24 E[d0²] d1 and puts the floor at u1 = .45 + 2 E[d0²]
// (E[d0²] = s²/2); the cubic fit has the d0² d1 term, and 24 d0⁴, even in d0
// and free of d1, leaves ∂/∂u1 at u0 = .6 alone: it finds the floor.
TEST(QuadraticModelTest, CubicTermRemovesTheValleyBiasOfTheQuadratic) {
  auto valley = [](const Vec& u) {
    return std::pow(u[0] - 0.6, 2) + 6 * std::pow(u[1] - 0.45 - 2 * std::pow(u[0] - 0.6, 2), 2);
  };
  const double s = 0.15;
  std::vector<Vec> pts;
  Vec values;
  for (double a : {-s, -0.5 * s, 0.0, 0.5 * s, s}) {
    for (double b : {-s, -0.5 * s, 0.0, 0.5 * s, s}) {
      pts.push_back({0.6 + a, 0.45 + b});
      values.push_back(valley(pts.back()));
    }
  }
  const Vec center{0.6, 0.45};
  QuadraticModel q, c;
  ASSERT_TRUE(q.Fit(pts, values, center, 5.0, 1e-12));
  ASSERT_TRUE(c.Fit(pts, values, center, 5.0, 1e-12, QuadraticModel::Terms::kCubic));
  // At u0 = .6 the gradient in u1 vanishes where the model puts the floor.
  auto floor_u1 = [&](const QuadraticModel& m) {
    double lo = 0.3, hi = 0.6;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (m.Gradient({0.6, mid})[1] > 0 ? hi : lo) = mid;
    }
    return 0.5 * (lo + hi);
  };
  // Weights at h = 10 differ from 1 by < 3e-4.
  EXPECT_NEAR(floor_u1(q), 0.45 + 2 * (s * s / 2), 1e-4);
  EXPECT_NEAR(floor_u1(c), 0.45, 1e-4);
}

// Noisy samples of a quadratic: the criterion keeps the quadratic; of the
// cubic above at the same noise, it takes the cubic.
TEST(QuadraticModelTest, CriterionPicksTheModelTheDataComeFrom) {
  const Vec center{0.5, 0.5};
  const std::vector<Vec> pts = UniformPoints(80, center, 0.3, 4);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  int quadratic_kept = 0, cubic_taken = 0;
  constexpr int kTrials = 20;
  for (int t = 0; t < kTrials; ++t) {
    Vec quad_values, cubic_values;
    for (const Vec& u : pts) {
      const double a = u[0] - 0.4, b = u[1] - 0.6;
      quad_values.push_back(1 + 0.5 * a - 2 * b + 3 * a * a + a * b + 4 * b * b + noise(rng));
      cubic_values.push_back(Cubic(u) + noise(rng));
    }
    QuadraticModel q, c;
    ASSERT_TRUE(q.Fit(pts, quad_values, center, 0.2));
    ASSERT_TRUE(c.Fit(pts, quad_values, center, 0.2, 1e-8, QuadraticModel::Terms::kCubic));
    quadratic_kept += q.information_criterion() < c.information_criterion();
    ASSERT_TRUE(q.Fit(pts, cubic_values, center, 0.2));
    ASSERT_TRUE(c.Fit(pts, cubic_values, center, 0.2, 1e-8, QuadraticModel::Terms::kCubic));
    cubic_taken += c.information_criterion() < q.information_criterion();
  }
  EXPECT_GE(quadratic_kept, 17) << "of " << kTrials;
  EXPECT_EQ(cubic_taken, kTrials);
}

// The same between the diagonal-Hessian and the full quadratic: data of a
// separable bowl keep the diagonal, a bowl with a cross term 2 d0 d1 the
// full Hessian.
TEST(QuadraticModelTest, CriterionDropsCrossTermsTheDataDoNotHold) {
  using Terms = QuadraticModel::Terms;
  const Vec center{0.5, 0.5};
  const std::vector<Vec> pts = UniformPoints(40, center, 0.3, 6);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  int diagonal_kept = 0, full_taken = 0;
  constexpr int kTrials = 20;
  for (int t = 0; t < kTrials; ++t) {
    Vec separable, crossed;
    for (const Vec& u : pts) {
      const double a = u[0] - 0.4, b = u[1] - 0.6;
      separable.push_back(3 * a * a + 4 * b * b + noise(rng));
      crossed.push_back(3 * a * a + 2 * a * b + 4 * b * b + noise(rng));
    }
    QuadraticModel full, diagonal;
    ASSERT_TRUE(full.Fit(pts, separable, center, 0.2));
    ASSERT_TRUE(diagonal.Fit(pts, separable, center, 0.2, 1e-8, Terms::kDiagonal));
    diagonal_kept += diagonal.information_criterion() < full.information_criterion();
    ASSERT_TRUE(full.Fit(pts, crossed, center, 0.2));
    ASSERT_TRUE(diagonal.Fit(pts, crossed, center, 0.2, 1e-8, Terms::kDiagonal));
    full_taken += full.information_criterion() < diagonal.information_criterion();
    // The diagonal fit has no cross term: its gradient in u0 ignores u1.
    EXPECT_NEAR(diagonal.Gradient({0.5, 0.9})[0], diagonal.Gradient({0.5, 0.1})[0], 1e-12);
  }
  EXPECT_GE(diagonal_kept, 17) << "of " << kTrials;
  EXPECT_EQ(full_taken, kTrials);
}

// The standard error of a difference of predictions against a second
// method: the spread of that difference over 2000 fits of the same design
// to independent Gaussian noise (σ 0.05). Fixed design, so the only
// randomness is the noise; the sandwich formula with the residual variance
// must match the replicates' SD within 10 % on average (its own estimate
// scatters with each fit's residuals).
TEST(QuadraticModelTest, DifferenceStandardErrorMatchesTheSpreadOverNoiseReplicates) {
  const Vec center{0.5, 0.5};
  const std::vector<Vec> pts = UniformPoints(30, center, 0.2, 11);
  const Vec a{0.45, 0.62}, b{0.58, 0.41};
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 0.05);
  constexpr int kReplicates = 2000;
  double sum = 0.0, sum2 = 0.0, se_sum = 0.0;
  for (int k = 0; k < kReplicates; ++k) {
    Vec values;
    for (const Vec& u : pts) values.push_back(Cubic(u) + noise(rng));
    QuadraticModel m;
    ASSERT_TRUE(m.Fit(pts, values, center, 0.1));
    const double d = m.Value(a) - m.Value(b);
    sum += d;
    sum2 += d * d;
    se_sum += m.DifferenceStandardError(a, b);
  }
  const double mean = sum / kReplicates;
  const double sd = std::sqrt(sum2 / kReplicates - mean * mean);
  const double se = se_sum / kReplicates;
  EXPECT_NEAR(se / sd, 1.0, 0.1) << "formula " << se << ", replicates " << sd;
  EXPECT_GT(sd, 0.005);  // the difference is not trivially determined
}

}  // namespace
}  // namespace ankletune::tuning
