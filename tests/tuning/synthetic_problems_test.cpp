#include "tuning/synthetic_problems.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <vector>

#include "tuning/synthetic_cost.h"

namespace ankletune::tuning {
namespace {

using Vec = std::vector<double>;

// Every grid point of the feasible box, step `h`.
void ForGrid(size_t n, double h, const std::function<void(const Vec&)>& f) {
  const int steps = static_cast<int>(std::lround(1.0 / h));
  Vec u(n, 0.0);
  std::vector<int> k(n, 0);
  while (true) {
    for (size_t i = 0; i < n; ++i) u[i] = k[i] * h;
    f(u);
    size_t i = 0;
    while (i < n && ++k[i] > steps) k[i++] = 0;
    if (i == n) return;
  }
}

// The stated optimum of each problem is the least feasible point of a grid
// search (a second method), and feasible itself.
TEST(SyntheticProblemsTest, StatedOptimumIsTheGridMinimum) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    ASSERT_FALSE(p.infeasible(p.optimum_u)) << p.name;
    const size_t n = p.optimum_u.size();
    double best = INFINITY;
    ForGrid(n, n <= 3 ? 0.01 : 0.05, [&](const Vec& u) {
      if (!p.infeasible(u)) best = std::min(best, p.true_cost(u));
    });
    EXPECT_GE(best, p.optimum_cost - 1e-12) << p.name;
    EXPECT_LE(best, p.optimum_cost + 0.01) << p.name;  // the grid gets close
  }
}

// The problems have what the walker has: one optimum on a bound, a cliff.
TEST(SyntheticProblemsTest, SetHoldsABoundOptimumAndACliff) {
  bool bound = false, cliff = false;
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    for (double v : p.optimum_u) bound = bound || v == 0.0 || v == 1.0;
    const Vec edge = {1.0, 0.5, 1.0};
    if (p.optimum_u.size() == 3 && p.infeasible(edge)) {
      cliff = true;
      const CostFunction f = MakeProblemCost(p, {});
      const Evaluation e = f(p.space.FromUnit(edge), {1});
      EXPECT_TRUE(e.infeasible);
      EXPECT_EQ(e.cost, SyntheticNoiseOptions{}.fall_penalty);
      EXPECT_EQ(Regret(p, p.space.FromUnit(edge)), SyntheticNoiseOptions{}.fall_penalty);
    }
  }
  EXPECT_TRUE(bound);
  EXPECT_TRUE(cliff);
}

double Correlation(const Vec& a, const Vec& b) {
  double ma = 0, mb = 0, sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    ma += a[i] / a.size();
    mb += b[i] / b.size();
  }
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

// Over many seeds the smooth noise has unit variance and the Gaussian
// covariance exp(−d²/(2ℓ²)) it states; hash noise is independent between
// points 1e-7 apart.
TEST(SyntheticProblemsTest, SmoothNoiseHasTheStatedCovariance) {
  constexpr double kEll = 0.2;
  constexpr int kSeeds = 4000;
  const Vec z0 = {0.3, 0.5, 0.1};
  for (double d : {0.1, 0.2, 0.4}) {
    const Vec z1 = {0.3 + d, 0.5, 0.1};
    Vec a, b;
    for (int s = 0; s < kSeeds; ++s) {
      a.push_back(SyntheticNoise(z0, {static_cast<uint64_t>(s)}, kEll));
      b.push_back(SyntheticNoise(z1, {static_cast<uint64_t>(s)}, kEll));
    }
    double var = 0.0;
    for (double v : a) var += v * v / kSeeds;
    EXPECT_NEAR(var, 1.0, 0.08) << "d " << d;
    // Sampling error of a correlation over 4000 pairs ≈ 0.016; the finite
    // feature count (128) adds its own.
    EXPECT_NEAR(Correlation(a, b), std::exp(-0.5 * d * d / (kEll * kEll)), 0.06) << "d " << d;
  }
  Vec a, b;
  for (int s = 0; s < kSeeds; ++s) {
    a.push_back(SyntheticNoise(z0, {static_cast<uint64_t>(s)}, 0.0));
    b.push_back(SyntheticNoise({0.3 + 1e-7, 0.5, 0.1}, {static_cast<uint64_t>(s)}, 0.0));
  }
  EXPECT_NEAR(Correlation(a, b), 0.0, 0.06);
}

}  // namespace
}  // namespace ankletune::tuning
