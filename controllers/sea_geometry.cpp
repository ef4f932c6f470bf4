// Closed forms of the series-elastic ankle (see sea_geometry.h).
#include "controllers/sea_geometry.h"

#include <cmath>

namespace ankletune::controllers {

bool SeaGeometry::IsValid() const {
  const float fields[] = {spring_stiffness_n_per_m, lever_arm_m, motor_offset_m,
                          motor_position_min_m, motor_position_max_m, ankle_angle_min_rad,
                          ankle_angle_max_rad, moment_min_nm, moment_max_nm};
  for (float f : fields) {
    if (!std::isfinite(f)) return false;
  }
  constexpr float kMaxAngleRad = 1.3962634f;  // 80 deg: keeps cos q well away from 0
  return spring_stiffness_n_per_m > 0.0f && lever_arm_m > 0.0f &&
         motor_position_min_m < motor_position_max_m &&
         ankle_angle_min_rad < ankle_angle_max_rad && moment_min_nm < moment_max_nm &&
         std::fabs(ankle_angle_min_rad) < kMaxAngleRad &&
         std::fabs(ankle_angle_max_rad) < kMaxAngleRad &&
         std::fabs(motor_position_min_m - motor_offset_m) < lever_arm_m &&
         std::fabs(motor_position_max_m - motor_offset_m) < lever_arm_m;
}

float SeaSpringCompression(const SeaGeometry& g, float motor_position_m, float ankle_angle_rad) {
  return motor_position_m - g.motor_offset_m + g.lever_arm_m * std::sin(ankle_angle_rad);
}

float SeaAnkleMoment(const SeaGeometry& g, float motor_position_m, float ankle_angle_rad) {
  return g.spring_stiffness_n_per_m * SeaSpringCompression(g, motor_position_m, ankle_angle_rad) *
         g.lever_arm_m * std::cos(ankle_angle_rad);
}

float SeaPassiveStiffness(const SeaGeometry& g, float motor_position_m, float ankle_angle_rad) {
  const float c = std::cos(ankle_angle_rad);
  const float s = std::sin(ankle_angle_rad);
  const float d = SeaSpringCompression(g, motor_position_m, ankle_angle_rad);
  return g.spring_stiffness_n_per_m * g.lever_arm_m * (g.lever_arm_m * c * c - d * s);
}

float SeaUnloadedAngle(const SeaGeometry& g, float motor_position_m) {
  float s = (g.motor_offset_m - motor_position_m) / g.lever_arm_m;
  if (s > 1.0f) s = 1.0f;
  if (s < -1.0f) s = -1.0f;
  return std::asin(s);
}

float SeaMotorPositionFor(const SeaGeometry& g, float ankle_angle_rad, float moment_nm) {
  return g.motor_offset_m +
         moment_nm / (g.spring_stiffness_n_per_m * g.lever_arm_m * std::cos(ankle_angle_rad)) -
         g.lever_arm_m * std::sin(ankle_angle_rad);
}

namespace {

LutAxis SpanAxis(float min, float max) {
  LutAxis a{};
  a.min = min;
  a.count = static_cast<uint16_t>(kLutMaxNodes);
  a.step = (max - min) / static_cast<float>(kLutMaxNodes - 1);
  a.reserved = 0;
  return a;
}

}  // namespace

void FillLutsFromGeometry(const SeaGeometry& g, Lut2d* lut1, Lut1d* lut2, Lut2d* lut3) {
  if (lut1 != nullptr) {
    *lut1 = Lut2d{};
    lut1->x = SpanAxis(g.motor_position_min_m, g.motor_position_max_m);
    lut1->y = SpanAxis(g.ankle_angle_min_rad, g.ankle_angle_max_rad);
    for (int ix = 0; ix < lut1->x.count; ++ix) {
      for (int iy = 0; iy < lut1->y.count; ++iy) {
        At(*lut1, ix, iy) = SeaAnkleMoment(g, AxisNode(lut1->x, ix), AxisNode(lut1->y, iy));
      }
    }
  }
  if (lut2 != nullptr) {
    *lut2 = Lut1d{};
    lut2->x = SpanAxis(g.motor_position_min_m, g.motor_position_max_m);
    for (int ix = 0; ix < lut2->x.count; ++ix) {
      lut2->values[ix] = SeaUnloadedAngle(g, AxisNode(lut2->x, ix));
    }
  }
  if (lut3 != nullptr) {
    *lut3 = Lut2d{};
    lut3->x = SpanAxis(g.ankle_angle_min_rad, g.ankle_angle_max_rad);
    lut3->y = SpanAxis(g.moment_min_nm, g.moment_max_nm);
    for (int ix = 0; ix < lut3->x.count; ++ix) {
      for (int iy = 0; iy < lut3->y.count; ++iy) {
        At(*lut3, ix, iy) = SeaMotorPositionFor(g, AxisNode(lut3->x, ix), AxisNode(lut3->y, iy));
      }
    }
  }
}

}  // namespace ankletune::controllers
