// Safety layer of the embedded controller: the device's hard parameter
// ranges (compile-time, so a parameter block cannot widen them), the
// operational limits a parameter block carries (motor travel and speed,
// joint range, sensor plausibility), the numbered fault and limit codes, and
// the sensor check and motor-command limiter the top-level controller calls
// every step. Nothing here allocates or raises exceptions.
//
// Fault codes are bit positions in ControlOutput::faults. They are numbered
// once and never renumbered (logs and the CAN status frame carry them).
#ifndef ANKLETUNE_CONTROLLERS_SAFETY_H_
#define ANKLETUNE_CONTROLLERS_SAFETY_H_

#include <cstdint>

namespace ankletune::controllers {

// Device ranges for the persisted parameters (SI). K_d spans the paper's
// 10-20 N m/deg with margin; below about K_p/2 (K_p ~ 5 N m/deg passive) the
// sampled admittance loop on the ROA geometry stops converging.
inline constexpr float kKdMinNmPerRad = 229.18312f;     // 4 N m/deg
inline constexpr float kKdMaxNmPerRad = 2291.8312f;     // 40 N m/deg
inline constexpr float kFeedbackGainMin = 0.0f;         // mm/deg
inline constexpr float kFeedbackGainMax = 1.5f;         // mm/deg
inline constexpr float kDampingMaxNmsPerRad = 100.0f;   // B_d in [0, 100]
inline constexpr float kInertiaMaxKgm2 = 5.0f;          // I_d in [0, 5]
// Hard envelope the operational limits must lie in.
inline constexpr float kHardMotorPositionMinM = -0.030f;
inline constexpr float kHardMotorPositionMaxM = 0.030f;
inline constexpr float kHardMotorSpeedMaxMPerS = 0.5f;
inline constexpr float kHardAnkleAngleMinRad = -0.7853982f;  // -45 deg
inline constexpr float kHardAnkleAngleMaxRad = 0.7853982f;   // +45 deg
inline constexpr float kHardGyroMaxRadPerS = 40.0f;
inline constexpr float kPeriodMinS = 1.0e-5f;
inline constexpr float kPeriodMaxS = 0.05f;

// Operational limits, persisted in the parameter block (SI).
struct SafetyLimits {
  float motor_position_min_m = -0.012f;
  float motor_position_max_m = 0.020f;
  float motor_speed_max_m_per_s = 0.15f;
  float ankle_angle_min_rad = -0.43633231f;  // -25 deg: sensor plausibility
  float ankle_angle_max_rad = 0.34906585f;   // +20 deg
  float gyro_max_rad_per_s = 15.0f;
  // A parameter swap is applied only while |M| is below this (unloaded foot).
  float swap_moment_max_nm = 5.0f;
  float reserved = 0.0f;
};

// Numbered bit positions of ControlOutput::faults; never renumber.
enum class Fault : uint8_t {
  kGyroNotFinite = 0,
  kGyroOutOfRange = 1,
  kAngleNotFinite = 2,
  kAngleOutOfRange = 3,
  kMotorPositionNotFinite = 4,
  kMotorPositionOutOfRange = 5,
  kPeriodInvalid = 6,
  kNotInitialised = 7,
  kParameterRejected = 8,   // Init() or RequestParameterSwap() refused a block
  kOutputNotFinite = 9,     // an internal result was non-finite; held
};

inline constexpr uint32_t FaultBit(Fault f) { return 1u << static_cast<uint8_t>(f); }
// Faults that make the sensor sample unusable: the output holds.
inline constexpr uint32_t kSensorFaultMask =
    FaultBit(Fault::kGyroNotFinite) | FaultBit(Fault::kGyroOutOfRange) |
    FaultBit(Fault::kAngleNotFinite) | FaultBit(Fault::kAngleOutOfRange) |
    FaultBit(Fault::kMotorPositionNotFinite) | FaultBit(Fault::kMotorPositionOutOfRange) |
    FaultBit(Fault::kPeriodInvalid);
// Latched faults that make admittance mode fall back to the TC.
inline constexpr uint32_t kFallbackFaultMask = kSensorFaultMask | FaultBit(Fault::kOutputNotFinite);

// Saturation codes (bits of ControlOutput::limit_flags), apart from faults.
enum class LimitFlag : uint8_t {
  kMotorPositionClamped = 0,
  kMotorRateClamped = 1,
  kLutClamped = 2,  // a table input left its axis and was clamped to the edge
};
inline constexpr uint8_t LimitBit(LimitFlag f) {
  return static_cast<uint8_t>(1u << static_cast<uint8_t>(f));
}

// True when the operational limits are finite, ordered and inside the hard
// envelope above.
bool AreLimitsValid(const SafetyLimits& limits);

// Fault bits for one sensor sample (0 when usable). A NaN or infinite value
// sets the *NotFinite bit; a finite value outside the limits the *OutOfRange
// bit; a period outside [kPeriodMinS, kPeriodMaxS] kPeriodInvalid.
uint32_t CheckSensors(const SafetyLimits& limits, float ankle_angle_rad, float motor_position_m,
                      float tibia_gyro_rad_per_s, float period_s);

// Clamps a motor command to the travel and, from the previous command, to
// the speed limit; the result is always inside the travel (a previous
// command outside it is first clamped). Sets limit bits in *limit_flags. A
// non-finite request returns the (clamped) previous command, itself assumed
// finite.
float LimitMotorCommand(const SafetyLimits& limits, float requested_m, float previous_m,
                        float period_s, uint8_t* limit_flags);

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_SAFETY_H_
