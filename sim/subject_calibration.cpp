// The simulated subject's prosthesis calibration (see subject_calibration.h).
#include "sim/subject_calibration.h"

#include <cmath>

#include "controllers/tibia_controller.h"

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

void FillHealthyPhaseMappedLut(const SubjectCalibration& c, controllers::Lut2d* lut) {
  controllers::Lut2d healthy;
  controllers::FillDefaultGaitLut(&healthy);
  *lut = healthy;
  for (int ix = 0; ix < lut->x.count; ++ix) {
    const float stride = static_cast<float>(
        StridePercentAtEstimate(c, static_cast<double>(controllers::AxisNode(lut->x, ix))));
    for (int iy = 0; iy < lut->y.count; ++iy) {
      controllers::At(*lut, ix, iy) =
          controllers::Evaluate(healthy, stride, controllers::AxisNode(lut->y, iy)).value;
    }
  }
}

}  // namespace

double StridePercentAtEstimate(const SubjectCalibration& c, double p) {
  const PhaseMapKnot* k = c.phase_map;
  const int n = c.phase_map_knots;
  double stride = p <= k[0].estimated_percent ? k[0].stride_percent : k[n - 1].stride_percent;
  for (int i = 0; i + 1 < n; ++i) {
    if (p > k[i].estimated_percent && p <= k[i + 1].estimated_percent) {
      const double s = (p - k[i].estimated_percent) / (k[i + 1].estimated_percent - k[i].estimated_percent);
      stride = k[i].stride_percent + (k[i + 1].stride_percent - k[i].stride_percent) * s;
      break;
    }
  }
  stride = std::fmod(stride, 100.0);
  return stride < 0.0 ? stride + 100.0 : stride;
}

void FillCalibratedGaitLut(const SubjectCalibration& c, controllers::Lut2d* lut) {
  using controllers::kLutMaxNodes;
  if (c.reference == GaitReference::kHealthyPhaseMapped) {
    FillHealthyPhaseMappedLut(c, lut);
    return;
  }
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
