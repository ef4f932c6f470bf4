// Newton inversions against the closed-form inverse of a bilinear surface
// M = a + b x + c q + d x q (which the cubic B-spline reproduces exactly):
//   x(q, M) = (M - a - c q) / (b + d q),   q_u(x) = -(a + b x) / (c + d x).
#include "ident/lut_inversion.h"

#include <gtest/gtest.h>

namespace ankletune::ident {
namespace {

constexpr double kA = -5.0, kB = 20000.0, kC = 300.0, kD = 50000.0;
constexpr double kRootTolerance = 1e-10;

BsplineSurface Bilinear() {
  BsplineSurface s(10, 8, -0.006, 0.010, -0.35, 0.26);
  for (int i = 0; i < s.nx(); ++i)
    for (int j = 0; j < s.ny(); ++j) {
      const double x = s.x_min() + (i - 1) * s.knot_step_x();
      const double q = s.y_min() + (j - 1) * s.knot_step_y();
      s.control_points()[i * s.ny() + j] = kA + kB * x + kC * q + kD * x * q;
    }
  return s;
}

TEST(LutInversion, MotorPositionMatchesClosedForm) {
  const BsplineSurface s = Bilinear();
  for (double q : {-0.3, -0.1, 0.0, 0.2}) {
    for (double m : {-40.0, 0.0, 25.0, 80.0}) {
      const double expected = (m - kA - kC * q) / (kB + kD * q);
      const InversionResult r = SolveMotorPosition(s, q, m, s.x_min(), s.x_max());
      EXPECT_TRUE(r.converged);
      EXPECT_NEAR(r.value, expected, kRootTolerance);
      EXPECT_EQ(r.extrapolated, expected < s.x_min() || expected > s.x_max()) << q << " " << m;
      EXPECT_LE(std::abs(r.residual_nm), kInversionTolerance_nm);
    }
  }
}

TEST(LutInversion, UnloadedAngleMatchesClosedForm) {
  const BsplineSurface s = Bilinear();
  for (double x : {-0.005, 0.0, 0.0002, 0.0004}) {
    const double expected = -(kA + kB * x) / (kC + kD * x);
    const InversionResult r = SolveUnloadedAngle(s, x, s.y_min(), s.y_max());
    EXPECT_TRUE(r.converged);
    EXPECT_NEAR(r.value, expected, kRootTolerance) << x;
    EXPECT_EQ(r.extrapolated, expected < s.y_min() || expected > s.y_max());
  }
}

// A root exactly on an end of the searched interval is that end, not the
// other one: the moment the surface takes at x_lo (and at x_hi) is asked for.
TEST(LutInversion, RootOnAnEndOfTheIntervalIsFound) {
  const BsplineSurface s = Bilinear();
  for (double q : {-0.3, 0.0, 0.2}) {
    for (double end : {s.x_min(), s.x_max()}) {
      const double m = kA + kB * end + kC * q + kD * end * q;
      const InversionResult r = SolveMotorPosition(s, q, s.Evaluate(end, q), s.x_min(), s.x_max());
      EXPECT_TRUE(r.converged);
      EXPECT_FALSE(r.extrapolated);
      EXPECT_NEAR(r.value, end, kRootTolerance) << "q " << q << " end " << end << " M " << m;
    }
  }
}

}  // namespace
}  // namespace ankletune::ident
