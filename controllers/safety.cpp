// Sensor checks, parameter-range checks and the motor-command limiter.
#include "controllers/safety.h"

#include <cmath>

namespace ankletune::controllers {

bool AreLimitsValid(const SafetyLimits& l) {
  const float fields[] = {l.motor_position_min_m, l.motor_position_max_m,
                          l.motor_speed_max_m_per_s, l.ankle_angle_min_rad,
                          l.ankle_angle_max_rad, l.gyro_max_rad_per_s, l.swap_moment_max_nm};
  for (float f : fields) {
    if (!std::isfinite(f)) return false;
  }
  return l.motor_position_min_m >= kHardMotorPositionMinM &&
         l.motor_position_max_m <= kHardMotorPositionMaxM &&
         l.motor_position_min_m < l.motor_position_max_m && l.motor_speed_max_m_per_s > 0.0f &&
         l.motor_speed_max_m_per_s <= kHardMotorSpeedMaxMPerS &&
         l.ankle_angle_min_rad >= kHardAnkleAngleMinRad &&
         l.ankle_angle_max_rad <= kHardAnkleAngleMaxRad &&
         l.ankle_angle_min_rad < l.ankle_angle_max_rad && l.gyro_max_rad_per_s > 0.0f &&
         l.gyro_max_rad_per_s <= kHardGyroMaxRadPerS && l.swap_moment_max_nm >= 0.0f;
}

uint32_t CheckSensors(const SafetyLimits& l, float ankle_angle_rad, float motor_position_m,
                      float tibia_gyro_rad_per_s, float period_s) {
  uint32_t faults = 0;
  if (!std::isfinite(tibia_gyro_rad_per_s)) {
    faults |= FaultBit(Fault::kGyroNotFinite);
  } else if (std::fabs(tibia_gyro_rad_per_s) > l.gyro_max_rad_per_s) {
    faults |= FaultBit(Fault::kGyroOutOfRange);
  }
  if (!std::isfinite(ankle_angle_rad)) {
    faults |= FaultBit(Fault::kAngleNotFinite);
  } else if (ankle_angle_rad < l.ankle_angle_min_rad || ankle_angle_rad > l.ankle_angle_max_rad) {
    faults |= FaultBit(Fault::kAngleOutOfRange);
  }
  // The encoder may read a little beyond the commanded travel (tracking
  // error, spring load); only a reading beyond the hard envelope is a fault.
  if (!std::isfinite(motor_position_m)) {
    faults |= FaultBit(Fault::kMotorPositionNotFinite);
  } else if (motor_position_m < kHardMotorPositionMinM ||
             motor_position_m > kHardMotorPositionMaxM) {
    faults |= FaultBit(Fault::kMotorPositionOutOfRange);
  }
  if (!(period_s >= kPeriodMinS && period_s <= kPeriodMaxS)) {
    faults |= FaultBit(Fault::kPeriodInvalid);
  }
  return faults;
}

float LimitMotorCommand(const SafetyLimits& l, float requested_m, float previous_m,
                        float period_s, uint8_t* limit_flags) {
  // The travel wins over the rate: a previous command outside the travel
  // (after a swap to a narrower travel) is first brought inside,
  // so the result always lies within the travel.
  float prev = previous_m;
  if (prev < l.motor_position_min_m) {
    prev = l.motor_position_min_m;
    *limit_flags |= LimitBit(LimitFlag::kMotorPositionClamped);
  } else if (prev > l.motor_position_max_m) {
    prev = l.motor_position_max_m;
    *limit_flags |= LimitBit(LimitFlag::kMotorPositionClamped);
  }
  if (!std::isfinite(requested_m)) return prev;
  float x = requested_m;
  if (x < l.motor_position_min_m) {
    x = l.motor_position_min_m;
    *limit_flags |= LimitBit(LimitFlag::kMotorPositionClamped);
  } else if (x > l.motor_position_max_m) {
    x = l.motor_position_max_m;
    *limit_flags |= LimitBit(LimitFlag::kMotorPositionClamped);
  }
  const float max_step = l.motor_speed_max_m_per_s * period_s;
  if (x > prev + max_step) {
    x = prev + max_step;
    *limit_flags |= LimitBit(LimitFlag::kMotorRateClamped);
  } else if (x < prev - max_step) {
    x = prev - max_step;
    *limit_flags |= LimitBit(LimitFlag::kMotorRateClamped);
  }
  return x;
}

}  // namespace ankletune::controllers
