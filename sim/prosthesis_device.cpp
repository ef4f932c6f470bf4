// Simulated series-elastic ankle driven by the device controller (see
// prosthesis_device.h).
#include "sim/prosthesis_device.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "controllers/sea_geometry.h"

namespace ankletune::sim {
namespace {
constexpr double kTwoPi = 6.283185307179586;
}  // namespace

bool DeviceOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(controller_rate_hz >= 500.0 && controller_rate_hz <= 1000.0))
    return fail("controller_rate_hz must be in [500, 1000] (the simulation steps at 1 kHz), got " +
                std::to_string(controller_rate_hz));
  if (!(motor_bandwidth_hz > 1.0 && motor_bandwidth_hz <= 100.0))
    return fail("motor_bandwidth_hz must be in (1, 100], got " + std::to_string(motor_bandwidth_hz));
  if (!(motor_damping_ratio > 0.1 && motor_damping_ratio <= 3.0))
    return fail("motor_damping_ratio must be in (0.1, 3], got " +
                std::to_string(motor_damping_ratio));
  if (!(motor_speed_max_m_per_s > 0.0) || !(motor_power_max_w > 0.0))
    return fail("motor speed and power limits must be positive");
  if (!(encoder_noise_rad >= 0.0) || !(motor_noise_m >= 0.0) || !(gyro_noise_rad_per_s >= 0.0) ||
      !(encoder_resolution_rad >= 0.0))
    return fail("sensor noise and resolution must be non-negative");
  return true;
}

ProsthesisDevice::ProsthesisDevice(const controllers::ParameterBlock& params,
                                   controllers::ControllerMode mode,
                                   const DeviceOptions& options, std::uint64_t seed)
    : opt_(options), params_(params), rng_(seed) {
  std::string error;
  if (!opt_.IsValid(&error)) throw std::invalid_argument("DeviceOptions: " + error);
  if (controllers::ValidateParameterBlock(params_) != controllers::ParameterFault::kNone) {
    throw std::invalid_argument("ProsthesisDevice: parameter block fails validation");
  }
  controller_.Init(params_, mode);
}

void ProsthesisDevice::Reset(double ankle_angle_rad) {
  x_m_ = controllers::SeaMotorPositionFor(geometry_, static_cast<float>(ankle_angle_rad), 0.0f);
  xdot_m_per_s_ = 0.0;
  command_m_ = x_m_;
  // Run the first control tick on the next Step().
  since_control_s_ = 1.0 / opt_.controller_rate_hz;
}

double ProsthesisDevice::Step(double dt_s, double q_rad, double tibia_rate_rad_per_s) {
  // Sensors as the device sees them.
  double q_meas = q_rad + opt_.encoder_noise_rad * normal_(rng_);
  if (opt_.encoder_resolution_rad > 0.0) {
    q_meas = std::round(q_meas / opt_.encoder_resolution_rad) * opt_.encoder_resolution_rad;
  }
  const double x_meas = x_m_ + opt_.motor_noise_m * normal_(rng_);
  const double w_meas = tibia_rate_rad_per_s + opt_.gyro_noise_rad_per_s * normal_(rng_);

  const double period_s = 1.0 / opt_.controller_rate_hz;
  since_control_s_ += dt_s;
  if (since_control_s_ + 1e-9 >= period_s) {
    since_control_s_ -= period_s;
    const controllers::SensorSample in{static_cast<float>(q_meas), static_cast<float>(x_meas),
                                       static_cast<float>(w_meas)};
    const controllers::ControlOutput out = controller_.Step(in, static_cast<float>(period_s));
    command_m_ = out.motor_position_command_m;
    faults_ = out.faults;
    last_.ankle_moment_nm = out.ankle_moment_nm;
    last_.gait_percent = out.gait_percent;
    last_.stride_length_m = controller_.state().tibia.stride_length_m;
  }

  // Low-level position loop, semi-implicit Euler, with speed and power caps.
  const double wn = kTwoPi * opt_.motor_bandwidth_hz;
  const double spring_force_n =
      static_cast<double>(geometry_.spring_stiffness_n_per_m) *
      static_cast<double>(controllers::SeaSpringCompression(
          geometry_, static_cast<float>(x_m_), static_cast<float>(q_rad)));
  double xdot = xdot_m_per_s_ +
                dt_s * (wn * wn * (command_m_ - x_m_) - 2.0 * opt_.motor_damping_ratio * wn *
                                                             xdot_m_per_s_);
  double speed_cap = opt_.motor_speed_max_m_per_s;
  if (std::abs(spring_force_n) > 1e-9) {
    speed_cap = std::min(speed_cap, opt_.motor_power_max_w / std::abs(spring_force_n));
  }
  xdot = std::clamp(xdot, -speed_cap, speed_cap);
  xdot_m_per_s_ = xdot;
  x_m_ += dt_s * xdot;
  x_m_ = std::clamp(x_m_, static_cast<double>(controllers::kHardMotorPositionMinM),
                    static_cast<double>(controllers::kHardMotorPositionMaxM));

  const double moment_nm = static_cast<double>(controllers::SeaAnkleMoment(
      geometry_, static_cast<float>(x_m_), static_cast<float>(q_rad)));
  const double power_w = std::abs(spring_force_n * xdot);
  peak_power_w_ = std::max(peak_power_w_, power_w);
  last_.ankle_angle_rad = q_meas;
  last_.motor_position_m = x_meas;
  last_.tibia_gyro_rad_per_s = w_meas;
  last_.spring_moment_nm = moment_nm;
  last_.motor_power_w = power_w;
  return moment_nm;
}

}  // namespace ankletune::sim
