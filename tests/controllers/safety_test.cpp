// Sensor checks, limit validation and the motor-command limiter, case by
// case against the documented rules.
#include "controllers/safety.h"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace ankletune::controllers {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kH = 0.001f;

TEST(Safety, EachSensorFaultHasItsBit) {
  const SafetyLimits l;
  EXPECT_EQ(CheckSensors(l, 0.0f, 0.0f, 0.0f, kH), 0u);
  EXPECT_EQ(CheckSensors(l, 0.0f, 0.0f, kNaN, kH), FaultBit(Fault::kGyroNotFinite));
  EXPECT_EQ(CheckSensors(l, 0.0f, 0.0f, 20.0f, kH), FaultBit(Fault::kGyroOutOfRange));
  EXPECT_EQ(CheckSensors(l, kInf, 0.0f, 0.0f, kH), FaultBit(Fault::kAngleNotFinite));
  EXPECT_EQ(CheckSensors(l, -0.5f, 0.0f, 0.0f, kH), FaultBit(Fault::kAngleOutOfRange));
  EXPECT_EQ(CheckSensors(l, 0.0f, -kInf, 0.0f, kH), FaultBit(Fault::kMotorPositionNotFinite));
  EXPECT_EQ(CheckSensors(l, 0.0f, 0.031f, 0.0f, kH), FaultBit(Fault::kMotorPositionOutOfRange));
  EXPECT_EQ(CheckSensors(l, 0.0f, 0.0f, 0.0f, 0.0f), FaultBit(Fault::kPeriodInvalid));
  EXPECT_EQ(CheckSensors(l, 0.0f, 0.0f, 0.0f, kNaN), FaultBit(Fault::kPeriodInvalid));
  EXPECT_EQ(CheckSensors(l, 0.0f, 0.0f, 0.0f, 1.0f), FaultBit(Fault::kPeriodInvalid));
  EXPECT_EQ(CheckSensors(l, kNaN, kNaN, kNaN, kNaN),
            FaultBit(Fault::kGyroNotFinite) | FaultBit(Fault::kAngleNotFinite) |
                FaultBit(Fault::kMotorPositionNotFinite) | FaultBit(Fault::kPeriodInvalid));
  // The range edges themselves are plausible.
  EXPECT_EQ(CheckSensors(l, l.ankle_angle_max_rad, kHardMotorPositionMaxM, l.gyro_max_rad_per_s, kH),
            0u);
}

TEST(Safety, FaultBitNumbersAreStable) {
  EXPECT_EQ(FaultBit(Fault::kGyroNotFinite), 1u << 0);
  EXPECT_EQ(FaultBit(Fault::kAngleOutOfRange), 1u << 3);
  EXPECT_EQ(FaultBit(Fault::kPeriodInvalid), 1u << 6);
  EXPECT_EQ(FaultBit(Fault::kNotInitialised), 1u << 7);
  EXPECT_EQ(FaultBit(Fault::kParameterRejected), 1u << 8);
  EXPECT_EQ(FaultBit(Fault::kOutputNotFinite), 1u << 9);
}

TEST(Safety, LimitsValidation) {
  EXPECT_TRUE(AreLimitsValid(SafetyLimits{}));
  SafetyLimits l;
  l.motor_position_min_m = l.motor_position_max_m;
  EXPECT_FALSE(AreLimitsValid(l));
  l = SafetyLimits{};
  l.motor_speed_max_m_per_s = 2.0f;  // beyond the hard envelope
  EXPECT_FALSE(AreLimitsValid(l));
  l = SafetyLimits{};
  l.ankle_angle_max_rad = kNaN;
  EXPECT_FALSE(AreLimitsValid(l));
  l = SafetyLimits{};
  l.gyro_max_rad_per_s = 0.0f;
  EXPECT_FALSE(AreLimitsValid(l));
}

TEST(Safety, MotorCommandLimiter) {
  const SafetyLimits l;
  const float step = l.motor_speed_max_m_per_s * kH;
  uint8_t flags = 0;
  EXPECT_EQ(LimitMotorCommand(l, 0.001f, 0.001f, kH, &flags), 0.001f);
  EXPECT_EQ(flags, 0);
  EXPECT_FLOAT_EQ(LimitMotorCommand(l, 0.01f, 0.0f, kH, &flags), step);
  EXPECT_EQ(flags, LimitBit(LimitFlag::kMotorRateClamped));
  flags = 0;
  EXPECT_FLOAT_EQ(LimitMotorCommand(l, -1.0f, l.motor_position_min_m, kH, &flags),
                  l.motor_position_min_m);
  EXPECT_EQ(flags, LimitBit(LimitFlag::kMotorPositionClamped));
  flags = 0;
  EXPECT_EQ(LimitMotorCommand(l, kNaN, 0.002f, kH, &flags), 0.002f);
  flags = 0;
  // A previous command outside the travel is brought inside first.
  EXPECT_EQ(LimitMotorCommand(l, 0.025f, 0.025f, kH, &flags), l.motor_position_max_m);
  EXPECT_NE(flags & LimitBit(LimitFlag::kMotorPositionClamped), 0);
}

}  // namespace
}  // namespace ankletune::controllers
