// The simulated subject's prosthesis calibration (see subject_calibration.h).
#include "sim/subject_calibration.h"

#include <cmath>

namespace ankletune::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSwingEndPercent = 92.0;

// Cosine ease from a to b as s goes 0 -> 1 (zero slope at both ends).
double Ease(double a, double b, double s) {
  s = s < 0.0 ? 0.0 : (s > 1.0 ? 1.0 : s);
  return a + (b - a) * 0.5 * (1.0 - std::cos(kPi * s));
}

double ReferenceDeg(const SubjectCalibration& c, double percent) {
  if (percent <= c.stance_end_percent) return c.stance_angle_deg;
  if (percent <= c.swing_start_percent)
    return Ease(c.stance_angle_deg, c.swing_angle_deg,
                (percent - c.stance_end_percent) / (c.swing_start_percent - c.stance_end_percent));
  if (percent <= kSwingEndPercent) return c.swing_angle_deg;
  return Ease(c.swing_angle_deg, c.stance_angle_deg,
              (percent - kSwingEndPercent) / (100.0 - kSwingEndPercent));
}

}  // namespace

void FillCalibratedGaitLut(const SubjectCalibration& c, controllers::Lut2d* lut) {
  using controllers::kLutMaxNodes;
  *lut = controllers::Lut2d{};
  lut->x = controllers::LutAxis{
      0.0f, controllers::kGaitLutPercentMax / static_cast<float>(kLutMaxNodes - 1),
      static_cast<uint16_t>(kLutMaxNodes), 0};
  lut->y = controllers::LutAxis{
      0.0f, controllers::kGaitLutStrideMax / static_cast<float>(kLutMaxNodes - 1),
      static_cast<uint16_t>(kLutMaxNodes), 0};
  for (int ix = 0; ix < lut->x.count; ++ix) {
    const double percent = static_cast<double>(controllers::AxisNode(lut->x, ix));
    const float value = static_cast<float>(ReferenceDeg(c, percent) * kPi / 180.0);
    for (int iy = 0; iy < lut->y.count; ++iy) controllers::At(*lut, ix, iy) = value;
  }
}

void ApplySubjectCalibration(const SubjectCalibration& c, controllers::ParameterBlock* block) {
  FillCalibratedGaitLut(c, &block->gait_lut);
  block->tibia.ssp_stride_length_m = static_cast<float>(c.ssp_stride_length_m);
  block->tibia.phase_offset_rad = static_cast<float>(c.phase_offset_rad);
}

}  // namespace ankletune::sim
