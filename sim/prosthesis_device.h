// The simulated ROA-like powered ankle: the device's own controller code
// (controllers/ProsthesisController, TC or AC) driving a series-elastic
// actuator through a low-level motor position loop, with the device's
// sensors.
//
// Signal path per simulation step (dt = the MuJoCo step):
//   sensors   ankle encoder q~ = quantise(q + n_q), motor encoder x~ =
//             quantise(x + n_x), tibia gyro w~ = w + n_w (seeded Gaussian n)
//   control   every 1 / controller_rate_hz: x_cmd = ProsthesisController::
//             Step({q~, x~, w~}, period) (the code that runs on the device)
//   motor     the low-level loop as a critically damped second-order
//             position servo of bandwidth f_bw (Hz),
//               x'' = w_n^2 (x_cmd - x) - 2 zeta w_n x',   w_n = 2 pi f_bw,
//             with |x'| limited to the motor's speed and to the 250 W power
//             limit of the ROA's motor, |F_spring x'| <= P_max
//   spring    M = SeaAnkleMoment(geometry, x, q) (controllers/sea_geometry.h:
//             377 kN/m spring on a lever), plantarflexion positive; the
//             caller applies -M to the dorsiflexion-positive MuJoCo joint.
#pragma once

#include <cstdint>
#include <random>
#include <string>

#include "controllers/parameter_block.h"
#include "controllers/prosthesis_controller.h"

namespace ankletune::sim {

struct DeviceOptions {
  double controller_rate_hz = 1000.0;   // the device's control loop (>= 500 Hz)
  // Low-level position loop. The AC's angle error closes through it with
  // time constant ≈ K_d / (k r^2 (1 + K/r) w), K in m/rad, w = pi f_bw:
  // 21 ms at K_d = 20 N·m/deg and 30 Hz, which left a ±0.45 deg loop between
  // the rising and falling stance branches and read 26-29 N·m/deg at 60 %
  // stance on rigid ground; at 80 Hz (8 ms) it reads 21.7-22.2 (seeds 1-3).
  double motor_bandwidth_hz = 80.0;
  double motor_damping_ratio = 1.0;
  double motor_speed_max_m_per_s = 0.25;
  double motor_power_max_w = 250.0;
  double encoder_noise_rad = 0.0005;    // ankle encoder, 1 sigma (≈ 0.03 deg)
  double encoder_resolution_rad = 0.00038;  // 14-bit over a turn
  double motor_noise_m = 2.0e-6;
  double gyro_noise_rad_per_s = 0.02;
  bool IsValid(std::string* error) const;
};

struct DeviceSample {
  double ankle_angle_rad = 0.0;       // what the encoder reads
  double motor_position_m = 0.0;      // what the motor encoder reads
  double tibia_gyro_rad_per_s = 0.0;  // what the gyro reads
  double ankle_moment_nm = 0.0;       // the controller's LUT1 estimate
  double spring_moment_nm = 0.0;      // the true spring moment (applied)
  double motor_power_w = 0.0;         // |F_spring x'|
  double gait_percent = 0.0;          // the tibia controller's phase estimate
  double stride_length_m = 0.0;       // its stride length estimate L_s (eq. (4))
};

class ProsthesisDevice {
 public:
  // `params` must pass controllers::ValidateParameterBlock (the caller
  // checks it at the host boundary).
  ProsthesisDevice(const controllers::ParameterBlock& params, controllers::ControllerMode mode,
                   const DeviceOptions& options, std::uint64_t seed);

  // Puts the motor where the spring is relaxed at ankle angle q.
  void Reset(double ankle_angle_rad);

  // Advances by dt_s with the true ankle angle q and the true sagittal tibia
  // rate; returns the spring moment (plantarflexion positive) to apply.
  double Step(double dt_s, double ankle_angle_rad, double tibia_rate_rad_per_s);

  // The operator's acknowledgement of latched faults (controllers/ keeps
  // admittance mode on the TC fallback until then).
  void ClearFaults() { controller_.ClearFaults(); faults_ = 0; }

  const DeviceSample& last() const { return last_; }
  double motor_position_m() const { return x_m_; }
  double peak_power_w() const { return peak_power_w_; }
  std::uint32_t faults() const { return faults_; }

 private:
  DeviceOptions opt_;
  controllers::ParameterBlock params_;
  controllers::SeaGeometry geometry_;
  controllers::ProsthesisController controller_;
  double x_m_ = 0.0, xdot_m_per_s_ = 0.0;
  double command_m_ = 0.0;
  double since_control_s_ = 0.0;
  double peak_power_w_ = 0.0;
  std::uint32_t faults_ = 0;
  DeviceSample last_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace ankletune::sim
