// The portable float atan2/sin/cos against double-precision references, and
// the special cases of C's atan2.
#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include "controllers/portable_math.h"

namespace ankletune::controllers {
namespace {

// Allowed error: 2 ulp of the float result plus 1e-7 absolute (the argument
// itself is a rounded float; the reference is exact for that float).
double Tolerance(double exact) {
  return 2.0 * std::ldexp(1.0, std::ilogb(std::fmax(std::fabs(exact), 1e-30)) - 23) + 1e-7;
}

TEST(PortableMath, Atan2MatchesDoubleOverThePlane) {
  double worst = 0.0;
  for (int i = -400; i <= 400; ++i) {
    for (int j = -400; j <= 400; ++j) {
      const float y = static_cast<float>(i) * 0.0125f * (1.0f + 0.001f * static_cast<float>(j % 7));
      const float x = static_cast<float>(j) * 0.0125f;
      if (x == 0.0f && y == 0.0f) continue;
      const double exact = std::atan2(static_cast<double>(y), static_cast<double>(x));
      const double got = static_cast<double>(PortableAtan2(y, x));
      ASSERT_LE(std::fabs(got - exact), Tolerance(exact)) << "y " << y << " x " << x;
      worst = std::fmax(worst, std::fabs(got - exact));
    }
  }
  EXPECT_LT(worst, 3e-7);
}

TEST(PortableMath, Atan2SmallAndLargeRatios) {
  for (float t : {1e-30f, 1e-10f, 1e-4f, 0.4142f, 0.41422f, 0.9999f, 1.0f, 1.0001f, 2.4142f,
                  1e4f, 1e20f}) {
    for (float sy : {1.0f, -1.0f}) {
      for (float sx : {1.0f, -1.0f}) {
        const double exact = std::atan2(static_cast<double>(sy * t), static_cast<double>(sx));
        EXPECT_NEAR(static_cast<double>(PortableAtan2(sy * t, sx)), exact, Tolerance(exact))
            << sy * t << ", " << sx;
      }
    }
  }
}

TEST(PortableMath, Atan2SpecialCasesFollowC) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  EXPECT_TRUE(std::isnan(PortableAtan2(nan, 1.0f)));
  EXPECT_TRUE(std::isnan(PortableAtan2(1.0f, nan)));
  for (auto [y, x] : {std::pair{0.0f, 0.0f}, {-0.0f, 0.0f}, {0.0f, -0.0f}, {-0.0f, -0.0f},
                      {0.0f, 2.0f}, {-0.0f, -2.0f}, {3.0f, 0.0f}, {-3.0f, -0.0f}, {inf, inf},
                      {-inf, inf}, {inf, -inf}, {-inf, -inf}, {1.0f, inf}, {-1.0f, -inf},
                      {inf, 5.0f}, {-inf, -5.0f}}) {
    const double exact = std::atan2(static_cast<double>(y), static_cast<double>(x));
    const float got = PortableAtan2(y, x);
    EXPECT_NEAR(static_cast<double>(got), exact, 1e-7) << y << ", " << x;
    EXPECT_EQ(std::signbit(got), std::signbit(exact)) << y << ", " << x;
  }
}

TEST(PortableMath, SinAndCosMatchDouble) {
  for (int i = -200000; i <= 200000; ++i) {
    const float x = static_cast<float>(i) * 1.0e-4f;  // [-20, 20] rad
    const double xd = static_cast<double>(x);
    ASSERT_NEAR(static_cast<double>(PortableSin(x)), std::sin(xd), Tolerance(std::sin(xd)))
        << x;
    ASSERT_NEAR(static_cast<double>(PortableCos(x)), std::cos(xd), Tolerance(std::cos(xd)))
        << x;
  }
  for (float x : {1e-30f, -1e-20f, 100.0f, -1234.5f, 9999.0f}) {
    EXPECT_NEAR(static_cast<double>(PortableSin(x)), std::sin(static_cast<double>(x)), 2e-7);
    EXPECT_NEAR(static_cast<double>(PortableCos(x)), std::cos(static_cast<double>(x)), 2e-7);
  }
}

TEST(PortableMath, NonFiniteGivesNaN) {
  const float inf = std::numeric_limits<float>::infinity();
  EXPECT_TRUE(std::isnan(PortableSin(inf)));
  EXPECT_TRUE(std::isnan(PortableCos(-inf)));
  EXPECT_TRUE(std::isnan(PortableSin(std::numeric_limits<float>::quiet_NaN())));
}

}  // namespace
}  // namespace ankletune::controllers
