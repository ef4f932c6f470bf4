// SEA geometry: closed forms against finite differences and round trips,
// realistic magnitudes, and the default tables against the closed forms.
#include "controllers/sea_geometry.h"

#include <cmath>

#include <gtest/gtest.h>

namespace ankletune::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// float evaluation of products ~1e4 N m/m x mm.
constexpr double kMomentToleranceNm = 2e-3;
constexpr double kRelativeDerivativeTolerance = 1e-3;
// Bilinear LUT error bound for the 32-node default grids (h^2/8 |f''|).
constexpr double kLut1ToleranceNm = 0.05;
constexpr double kLut2ToleranceRad = 5e-4;
constexpr double kLut3ToleranceM = 2e-6;

// Written independently in double: d = x - x0 + r sin q; M = k d r cos q.
double MomentReference(const SeaGeometry& g, double x, double q) {
  const double k = g.spring_stiffness_n_per_m, r = g.lever_arm_m, x0 = g.motor_offset_m;
  return k * (x - x0 + r * std::sin(q)) * r * std::cos(q);
}

TEST(SeaGeometry, DefaultsAreValidAndRealistic) {
  const SeaGeometry g;
  EXPECT_TRUE(g.IsValid());
  EXPECT_EQ(g.spring_stiffness_n_per_m, 377000.0f);
  // Passive stiffness k r^2 near the paper's TC quasi-stiffness (~5 N m/deg).
  const double passive = static_cast<double>(SeaPassiveStiffness(g, 0.0f, 0.0f)) * kDeg;
  EXPECT_GT(passive, 4.0);
  EXPECT_LT(passive, 7.0);
  // The 1.2 N m/kg x 59 kg stance peak needs a few mm of compression.
  const float x = SeaMotorPositionFor(g, 0.0f, 70.8f);
  EXPECT_GT(x, 0.003f);
  EXPECT_LT(x, 0.008f);
}

TEST(SeaGeometry, MomentMatchesReferenceAndIsMonotone) {
  const SeaGeometry g;
  for (double q = -20 * kDeg; q <= 15 * kDeg; q += 0.7 * kDeg) {
    for (double x = -0.012; x <= 0.020; x += 0.0013) {
      EXPECT_NEAR(SeaAnkleMoment(g, static_cast<float>(x), static_cast<float>(q)),
                  MomentReference(g, x, q), kMomentToleranceNm);
      const double h = 1e-6;
      const double dmdx = (MomentReference(g, x + h, q) - MomentReference(g, x - h, q)) / (2 * h);
      const double dmdq =
          (MomentReference(g, x, q + 1e-6) - MomentReference(g, x, q - 1e-6)) / 2e-6;
      EXPECT_GT(dmdx, 0.0);
      EXPECT_GT(dmdq, 0.0);
      EXPECT_NEAR(SeaPassiveStiffness(g, static_cast<float>(x), static_cast<float>(q)), dmdq,
                  kRelativeDerivativeTolerance * std::fabs(dmdq));
    }
  }
}

TEST(SeaGeometry, InversesRoundTrip) {
  const SeaGeometry g;
  for (double x = -0.012; x <= 0.020; x += 0.001) {
    const float qu = SeaUnloadedAngle(g, static_cast<float>(x));
    EXPECT_NEAR(MomentReference(g, x, qu), 0.0, kMomentToleranceNm);
  }
  for (double q = -20 * kDeg; q <= 15 * kDeg; q += 1.1 * kDeg) {
    for (double m = -30; m <= 130; m += 7.3) {
      const float x = SeaMotorPositionFor(g, static_cast<float>(q), static_cast<float>(m));
      EXPECT_NEAR(MomentReference(g, x, q), m, kMomentToleranceNm * 10);
    }
  }
}

TEST(SeaGeometry, InvalidGeometriesAreRefused) {
  SeaGeometry g;
  g.lever_arm_m = 0.0f;
  EXPECT_FALSE(g.IsValid());
  g = SeaGeometry{};
  g.motor_position_max_m = 0.05f;  // beyond the lever: no unloaded angle
  EXPECT_FALSE(g.IsValid());
  g = SeaGeometry{};
  g.ankle_angle_min_rad = g.ankle_angle_max_rad;
  EXPECT_FALSE(g.IsValid());
}

TEST(SeaGeometry, DefaultTablesMatchTheClosedForms) {
  const SeaGeometry g;
  Lut2d lut1{}, lut3{};
  Lut1d lut2{};
  FillLutsFromGeometry(g, &lut1, &lut2, &lut3);
  ASSERT_TRUE(IsValidAxis(lut1.x) && IsValidAxis(lut1.y) && IsValidAxis(lut2.x) &&
              IsValidAxis(lut3.x) && IsValidAxis(lut3.y));
  EXPECT_NEAR(lut1.x.min, g.motor_position_min_m, 1e-9);
  EXPECT_NEAR(AxisMax(lut1.x), g.motor_position_max_m, 1e-7);
  EXPECT_NEAR(AxisMax(lut3.y), g.moment_max_nm, 1e-4);
  for (double q = -19.7 * kDeg; q <= 14.8 * kDeg; q += 0.37 * kDeg) {
    for (double x = -0.0119; x <= 0.0199; x += 0.00071) {
      const LutResult m = Evaluate(lut1, static_cast<float>(x), static_cast<float>(q));
      EXPECT_FALSE(m.out_of_range);
      EXPECT_NEAR(m.value, MomentReference(g, x, q), kLut1ToleranceNm);
      if (m.value > g.moment_min_nm && m.value < g.moment_max_nm) {
        // LUT3 inverts LUT1.
        const LutResult xb = Evaluate(lut3, static_cast<float>(q), m.value);
        EXPECT_NEAR(xb.value, x, kLut3ToleranceM + kLut1ToleranceNm / 1e4);
      }
    }
  }
  for (double x = -0.0119; x <= 0.0199; x += 0.00031) {
    const double ref = std::asin((static_cast<double>(g.motor_offset_m) - x) / static_cast<double>(g.lever_arm_m));
    EXPECT_NEAR(Evaluate(lut2, static_cast<float>(x)).value, ref, kLut2ToleranceRad);
  }
}

}  // namespace
}  // namespace ankletune::controllers
