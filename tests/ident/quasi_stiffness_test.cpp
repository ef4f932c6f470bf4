// Quasi-stiffness estimator on curves whose slope is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "datasets/units.h"
#include "ident/quasi_stiffness.h"

namespace ankletune::ident {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kExactTolerance = 1e-9;   // relative, exact linear relation
constexpr double kCurvedTolerance = 0.01;  // relative, smooth non-linear relation

// A stance angle profile with a plateau-free rise over 20-85 % (rad).
double Angle(double s) { return 0.02 + 0.25 * s - 0.12 * std::sin(kPi * s) + 0.05 * s * s; }

std::vector<double> Curve(double (*f)(double)) {
  std::vector<double> v(101);
  for (size_t p = 0; p < 101; ++p) v[p] = f(static_cast<double>(p) / 100.0);
  return v;
}

TEST(QuasiStiffness, LinearRelationGivesItsSlopeEverywhere) {
  constexpr double kK = 300.0, kQ0 = -0.2;
  const std::vector<double> q = Curve(Angle);
  std::vector<double> m(101);
  for (size_t p = 0; p < 101; ++p) m[p] = kK * (q[p] - kQ0);
  const QuasiStiffnessResult r = EstimateQuasiStiffness({q}, {m});
  ASSERT_EQ(r.stance_pct.size(), 66u);
  EXPECT_EQ(r.stance_pct.front(), 20);
  EXPECT_EQ(r.stance_pct.back(), 85);
  for (double k : r.value_nm_per_rad) EXPECT_NEAR(k, kK, kExactTolerance * kK);
  EXPECT_NEAR(r.at_60pct_nm_per_rad, kK, kExactTolerance * kK);
  EXPECT_NEAR(r.mean_20_85_nm_per_rad, kK, kExactTolerance * kK);
}

TEST(QuasiStiffness, QuadraticRelationGivesTheLocalDerivative) {
  // M = a q + b q^2: dM/dq = a + 2 b q at each bin.
  constexpr double kA = 250.0, kB = 400.0;
  const std::vector<double> q = Curve(Angle);
  std::vector<double> m(101);
  for (size_t p = 0; p < 101; ++p) m[p] = kA * q[p] + kB * q[p] * q[p];
  const std::vector<double> k = LocalSlopes(q, m);
  for (size_t i = 0; i < k.size(); ++i) {
    const double expected = kA + 2.0 * kB * q[20 + i];
    EXPECT_NEAR(k[i], expected, kCurvedTolerance * expected) << "bin " << 20 + i;
  }
}

TEST(QuasiStiffness, HuberWeightsResistAnOutlier) {
  // One corrupted point on an exact line: the robust fit stays on the line
  // to 1 %, where ordinary least squares is pulled several per cent.
  constexpr double kK = 300.0;
  constexpr double kRobustTolerance = 0.01;
  const std::vector<double> q = Curve(Angle);
  std::vector<double> m(101);
  for (size_t p = 0; p < 101; ++p) m[p] = kK * q[p];
  m[62] += 15.0;
  QuasiStiffnessOptions plain;
  plain.huber_iterations = 0;
  const double robust = LocalSlopes(q, m)[60 - 20];
  const double ols = LocalSlopes(q, m, plain)[60 - 20];
  EXPECT_NEAR(robust, kK, kRobustTolerance * kK);
  EXPECT_GT(std::abs(ols - kK), 3.0 * kRobustTolerance * kK);
}

TEST(QuasiStiffness, BootstrapIntervalCoversTheTruthAndIsSeeded) {
  constexpr double kK = 280.0;
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<std::vector<double>> qs, ms;
  for (int i = 0; i < 60; ++i) {
    std::vector<double> q = Curve(Angle), m(101);
    const double scale = 1.0 + 0.05 * g(rng);
    for (size_t p = 0; p < 101; ++p) {
      q[p] *= scale;
      m[p] = kK * (q[p] + 0.1) + 2.0 * g(rng);
    }
    qs.push_back(q);
    ms.push_back(m);
  }
  const QuasiStiffnessResult a = EstimateQuasiStiffness(qs, ms);
  const QuasiStiffnessResult b = EstimateQuasiStiffness(qs, ms);
  EXPECT_EQ(a.ci_low_nm_per_rad, b.ci_low_nm_per_rad);
  EXPECT_LT(a.mean_20_85_ci_low, kK);
  EXPECT_GT(a.mean_20_85_ci_high, kK);
  EXPECT_LT(a.at_60pct_ci_low, a.at_60pct_nm_per_rad);
  EXPECT_GT(a.at_60pct_ci_high, a.at_60pct_nm_per_rad);
  size_t covered = 0;
  for (size_t i = 0; i < a.value_nm_per_rad.size(); ++i) {
    covered += a.ci_low_nm_per_rad[i] <= kK && kK <= a.ci_high_nm_per_rad[i];
  }
  // A 95 % interval per bin: most bins cover the truth.
  EXPECT_GE(covered, 55u);
}

TEST(QuasiStiffness, JsonIsInNmPerDegWithTracking) {
  const double k_nm_per_rad = datasets::units::NmPerDegToNmPerRad(15.0);
  const std::vector<double> q = Curve(Angle);
  std::vector<double> m(101);
  for (size_t p = 0; p < 101; ++p) m[p] = k_nm_per_rad * q[p];
  QuasiStiffnessOptions o;
  o.bootstrap_samples = 20;
  const nlohmann::json j = ToJson(EstimateQuasiStiffness(
      {q, q}, {m, m}, o, datasets::units::NmPerDegToNmPerRad(12.0)));
  EXPECT_NEAR(j["at_60pct_stance_nm_per_deg"].get<double>(), 15.0, 1e-9);
  EXPECT_NEAR(j["mean_20_85_nm_per_deg"].get<double>(), 15.0, 1e-9);
  EXPECT_NEAR(j["k_d_nm_per_deg"].get<double>(), 12.0, 1e-9);
  EXPECT_NEAR(j["tracking"]["error_at_60pct_nm_per_deg"].get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(j["tracking"]["relative_error_at_60pct"].get<double>(), 0.25, 1e-9);
  ASSERT_EQ(j["curve"].size(), 66u);
  EXPECT_EQ(j["curve"][40]["stance_pct"].get<int>(), 60);
  EXPECT_NEAR(j["curve"][40]["value"].get<double>(), 15.0, 1e-9);
}

TEST(QuasiStiffness, BadInputIsRejected) {
  EXPECT_THROW(EstimateQuasiStiffness({}, {}), std::invalid_argument);
  EXPECT_THROW(EstimateQuasiStiffness({std::vector<double>(50, 0.0)}, {std::vector<double>(50, 0.0)}),
               std::invalid_argument);
  QuasiStiffnessOptions o;
  o.window_start_pct = 90;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("90"), std::string::npos);
}

}  // namespace
}  // namespace ankletune::ident
