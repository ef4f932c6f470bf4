// What one simulated walking trial is: subject, terrain, speed, prosthesis
// controller and its parameters, length, seed, and the model's options.
//
// Plain fields with in-class defaults (the paper's experiment: 59 kg subject,
// 0.65 m/s, TC, rigid belts, 200 strides). Validate() runs before anything is
// simulated; LoadSimulationConfig() is the one place that reads a config file.
//
// Config file (TOML; every key optional, unknown keys are errors):
//   [subject]    mass_kg = 59.0, leg_length_m = 0.9, id = "SIM"
//   [terrain]    left_kn_per_m = "rigid" | 63.0, right_kn_per_m = ...
//   [walking]    speed_m_per_s = 0.65, pre_swing_knee_deg = 20.05 (0..68.75),
//                pre_swing_knee_nm_per_rad = 120 (0..600; walking_controller.h),
//                terminal_swing_knee_deg (0..68.75; absent: off),
//                lanes = "free" | "own-belt" (each foot on its own belt:
//                WithOwnBeltLanes, walking_controller.h), toe_out_deg = 0
//                (0..20; "own-belt" sets 6)
//   [controller] kind = "tibia" | "admittance", k_d_nm_per_deg = 15.0,
//                feedback_gain_k = 0.45, b_d_nms_per_deg = 0.0,
//                equilibrium_offset_deg = 0.0,
//                gait_reference = "walker" | "healthy" (subject_calibration.h),
//                parameter_image = "fitted.bin"  (a sealed parameter block,
//                                                 e.g. from deploy/, for LUTs)
//   [trial]      strides = 200, seed = 1, warmup_strides = 5
//   [model]      harness_damping_n_s_per_m = 300.0, harness_centering_n_per_m = 100.0,
//                harness_ap_damping_n_s_per_m = 60.0,
//                harness_yaw_stiffness_nm_per_rad = 60.0,
//                harness_yaw_damping_nms_per_rad = 15.0, belt_damping_n_s_per_m,
//                belt_mass_kg, motor_bandwidth_hz, controller_rate_hz,
//                noise_scale (walking variability, 0..5)
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>
#include <string>

#include "controllers/parameter_block.h"
#include "datasets/session.h"
#include "sim/prosthesis_device.h"
#include "sim/subject_calibration.h"
#include "sim/walking_controller.h"

namespace ankletune::sim {

struct SimulationConfig {
  datasets::SubjectInfo subject{"SIM", 59.0, 0.9, datasets::Side::kLeft};
  double k_left_n_per_m = std::numeric_limits<double>::infinity();   // +inf = rigid
  double k_right_n_per_m = std::numeric_limits<double>::infinity();
  double belt_mass_kg = 10.0;
  double belt_damping_n_s_per_m = 500.0;
  // The experiment's safety harness, modelled as lateral (ML) damping of the
  // trunk against the lab frame; it never carries weight. See README.md.
  double harness_damping_n_s_per_m = 300.0;
  // The harness rope's weak pull back toward the belts' centre line (ML).
  double harness_centering_n_per_m = 100.0;
  // Fore-aft damping of the trunk against the treadmill frame (the harness
  // is tied to the lab, where a treadmill walker stays).
  double harness_ap_damping_n_s_per_m = 60.0;
  double harness_yaw_stiffness_nm_per_rad = 60.0;
  double harness_yaw_damping_nms_per_rad = 15.0;
  double speed_m_per_s = 0.65;
  datasets::ControllerKind controller = datasets::ControllerKind::kTibia;
  double k_d_nm_per_rad = 15.0 * 57.29577951308232;   // AC K_d
  double feedback_gain_k = 0.45;                      // AC K (mm/deg)
  double b_d_nms_per_rad = 0.0;                       // AC B_d
  // Added to the gait LUT's reference, hence to the AC's equilibrium q_e
  // (controllers::ShiftGaitReference); |offset| <= 10 deg.
  double equilibrium_offset_rad = 0.0;
  // LUTs and the rest of the block; the AC fields above override it.
  std::optional<controllers::ParameterBlock> parameter_image;
  std::string parameter_image_path;  // for the session notes
  // The subject-specific TC settings and gait LUT for this walker, applied
  // when there is no parameter image (sim/subject_calibration.h).
  SubjectCalibration calibration;
  int strides = 200;          // recorded strides (left foot strike to strike)
  // Walked before recording starts; the prosthesis takes over from a
  // biological ankle model over them.
  int warmup_strides = 5;
  std::uint64_t seed = 1;
  WalkingOptions walking;
  DeviceOptions device;

  // Checks every field; on failure names the field, value and allowed range.
  bool Validate(std::string* error) const;

  // The parameter block the device runs: the image (or the defaults) with
  // K_d, K and B_d from this config, sealed.
  controllers::ParameterBlock MakeParameterBlock() const;
};

// Reads a config file; throws datasets::InputError naming the file, the key
// (and line:column) and what was expected, for syntax errors, unknown keys,
// wrong types, out-of-range values (validated with Validate()) and a missing
// or invalid parameter image.
SimulationConfig LoadSimulationConfig(const std::filesystem::path& path);

// Reads a sealed parameter block image (raw kParameterBlockSize bytes);
// throws InputError if the file is missing, has the wrong size or fails
// ValidateParameterBlock (the fault is named).
controllers::ParameterBlock ReadParameterImage(const std::filesystem::path& path);

}  // namespace ankletune::sim
