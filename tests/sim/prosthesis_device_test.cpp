// The simulated device: spring moment from the SEA geometry, the 250 W power
// limit, the motor loop's bandwidth and determinism, with the real
// controllers/ code in the loop and a synthetic gait driving its sensors.
#include "sim/prosthesis_device.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "controllers/parameter_block.h"

namespace ankletune::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDt = 0.001;
constexpr double kMomentToleranceNm = 1e-3;   // float geometry vs double formula
constexpr double kPowerToleranceW = 1e-6;

struct Trace {
  std::vector<double> moment_nm, motor_m, power_w;
};

// A 1.4 s stride: ankle angle and tibia rate sinusoids of walking amplitude.
Trace RunSyntheticGait(controllers::ControllerMode mode, std::uint64_t seed, DeviceOptions o = {}) {
  ProsthesisDevice device(controllers::MakeDefaultParameterBlock(), mode, o, seed);
  device.Reset(0.0);
  Trace trace;
  const double w = 2.0 * kPi / 1.4;
  for (int i = 0; i < 10000; ++i) {
    const double t = i * kDt;
    const double q = 0.15 * std::sin(w * t);
    const double tibia_rate = 2.0 * std::cos(w * t);
    trace.moment_nm.push_back(device.Step(kDt, q, tibia_rate));
    trace.motor_m.push_back(device.motor_position_m());
    trace.power_w.push_back(device.last().motor_power_w);
    // Independent reference for the applied moment: M = k (x - x0 + r sin q) r cos q.
    const double k = 377000.0, r = 0.028;
    const double x = device.motor_position_m();
    const double expected = k * (x + r * std::sin(q)) * r * std::cos(q);
    EXPECT_NEAR(trace.moment_nm.back(), expected, kMomentToleranceNm) << "t = " << t;
  }
  return trace;
}

TEST(ProsthesisDevice, AppliesTheSeaSpringMomentOfTheSimulatedMotorPosition) {
  RunSyntheticGait(controllers::ControllerMode::kTibia, 1);
}

TEST(ProsthesisDevice, NeverExceedsThePowerLimit) {
  DeviceOptions o;
  o.motor_power_max_w = 40.0;  // low enough that the cap binds
  const Trace t = RunSyntheticGait(controllers::ControllerMode::kAdmittance, 2, o);
  const double peak = *std::max_element(t.power_w.begin(), t.power_w.end());
  EXPECT_LE(peak, 40.0 + kPowerToleranceW);
  EXPECT_GT(peak, 0.5 * 40.0) << "the synthetic gait should load the motor";
}

TEST(ProsthesisDevice, SameSeedSameTraceOtherSeedDiffers) {
  const Trace a = RunSyntheticGait(controllers::ControllerMode::kAdmittance, 7);
  const Trace b = RunSyntheticGait(controllers::ControllerMode::kAdmittance, 7);
  const Trace c = RunSyntheticGait(controllers::ControllerMode::kAdmittance, 8);
  EXPECT_EQ(a.motor_m, b.motor_m);
  EXPECT_NE(a.motor_m, c.motor_m);
}

TEST(ProsthesisDevice, RejectsAControllerRateBelow500Hz) {
  DeviceOptions o;
  o.controller_rate_hz = 400.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("controller_rate_hz"), std::string::npos);
}

}  // namespace
}  // namespace ankletune::sim
