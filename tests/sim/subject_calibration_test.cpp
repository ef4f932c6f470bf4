// The subject calibration's healthy reference: the default table's healthy
// trajectory re-indexed through the walker's phase map. Checked against the
// default table itself (identity map) and against the healthy key points in
// closed form (controllers/tibia_controller.cpp: -15 deg at 62 % of the
// stride, +10 deg at 45 %, scaled by 0.3 + 0.7 L_n).
#include "sim/subject_calibration.h"

#include <gtest/gtest.h>

#include "controllers/tibia_controller.h"

namespace ankletune::sim {
namespace {

constexpr double kDegPerRad = 180.0 / 3.14159265358979323846;

SubjectCalibration Healthy(std::initializer_list<PhaseMapKnot> knots) {
  SubjectCalibration c;
  c.reference = GaitReference::kHealthyPhaseMapped;
  c.phase_map_knots = 0;
  for (const PhaseMapKnot& k : knots) c.phase_map[c.phase_map_knots++] = k;
  return c;
}

double TableDeg(const controllers::Lut2d& lut, int ix, int iy) {
  return static_cast<double>(controllers::At(lut, ix, iy)) * kDegPerRad;
}

TEST(SubjectCalibration, IdentityPhaseMapGivesTheDefaultHealthyTable) {
  controllers::Lut2d healthy, mapped;
  controllers::FillDefaultGaitLut(&healthy);
  FillCalibratedGaitLut(Healthy({{0.0, 0.0}, {100.0, 100.0}}), &mapped);
  for (int ix = 0; ix + 1 < mapped.x.count; ++ix)
    for (int iy = 0; iy < mapped.y.count; ++iy)
      EXPECT_NEAR(TableDeg(mapped, ix, iy), TableDeg(healthy, ix, iy), 1e-4) << ix << " " << iy;
}

TEST(SubjectCalibration, PhaseMapMovesPushOffAndTheDorsiflexionPeakToTheirKnots) {
  // Knots on LUT nodes (100/31 % apart): node 13 reads stride 62 % (the
  // healthy push-off, -15 deg), node 8 reads stride 45 % (+10 deg). At
  // L_n = 1.5 (the last y node) the excursions are 1.35 times those. The
  // default table's own nodes sit up to 1.6 % of the stride away from the
  // key points, so it reads them within 0.6 deg after interpolation.
  const double node = 100.0 / 31.0;
  const SubjectCalibration c =
      Healthy({{0.0, 0.0}, {8 * node, 45.0}, {13 * node, 62.0}, {100.0, 100.0}});
  controllers::Lut2d lut;
  FillCalibratedGaitLut(c, &lut);
  const int last_y = lut.y.count - 1;
  EXPECT_NEAR(TableDeg(lut, 13, last_y), -15.0 * 1.35, 0.6);
  EXPECT_NEAR(TableDeg(lut, 8, last_y), 10.0 * 1.35, 0.6);
  // The same healthy angles, not the walker's flat +4 deg.
  SubjectCalibration flat;
  controllers::Lut2d walker;
  FillCalibratedGaitLut(flat, &walker);
  EXPECT_NEAR(TableDeg(walker, 13, last_y), 4.0, 1e-3);
}

TEST(SubjectCalibration, StridePercentIsPiecewiseLinearAndWraps) {
  const SubjectCalibration c = Healthy({{0.0, -3.0}, {42.0, 61.0}, {100.0, 97.0}});
  EXPECT_NEAR(StridePercentAtEstimate(c, 0.0), 97.0, 1e-9);   // -3 wraps to 97
  EXPECT_NEAR(StridePercentAtEstimate(c, 21.0), 29.0, 1e-9);  // half way: (-3 + 61) / 2
  EXPECT_NEAR(StridePercentAtEstimate(c, 42.0), 61.0, 1e-9);
  EXPECT_NEAR(StridePercentAtEstimate(c, 71.0), 79.0, 1e-9);
  EXPECT_NEAR(StridePercentAtEstimate(c, 100.0), 97.0, 1e-9);
}

}  // namespace
}  // namespace ankletune::sim
