// One simulated walking trial, start to finish, with no files involved:
// tuning/ calls Simulate() directly (several in parallel threads), the
// `ankletune simulate` command writes its session with WriteSession().
//
//   sim::SimulationConfig config;                  // defaults: TC, rigid, 200 strides
//   config.controller = datasets::ControllerKind::kAdmittance;
//   config.k_d_nm_per_rad = 20.0 * 57.2958;
//   config.k_left_n_per_m = config.k_right_n_per_m = 63e3;
//   sim::SimulationResult r = sim::Simulate(config);
//   if (!r.summary.fell) datasets::WriteSession("out/AC20_63", r.session);
//
// The loop, per 1 ms MuJoCo step: mj_step1; the walking controller sets the
// intact joints' torques; the prosthesis device (the real controllers/ code
// at controller_rate_hz) sets the left ankle's; mj_step2; contacts give the
// per-foot loads, CoP and true gait events; recorders sample at the session
// rates. Falls end the trial.
//
// Frames: the walker moves overground at the belt speed over belts fixed in
// the world, which for a constant-speed treadmill is the same mechanics
// (Galilean invariance); the recorded markers and CoP are expressed in the
// treadmill frame, y_lab = y_world - speed * t, as a lab would record them.
//
// Thread safety: every call builds its own mjModel and mjData (the model
// compile is serialised inside walker_model.cpp); nothing else is shared.
#pragma once

#include <functional>
#include <string>

#include "datasets/session.h"
#include "sim/gait_monitor.h"
#include "sim/simulation_config.h"

namespace ankletune::sim {

struct SimulationSummary {
  bool fell = false;
  bool fell_in_warmup = false;
  double fall_time_s = 0.0;      // from the recording start (from the simulation
                                 // start if the fall came during the warm-up)
  std::string fall_reason;       // "pelvis height", "trunk tilt", "non-foot contact", ...
  int strides = 0;               // completed recorded strides
  double duration_s = 0.0;       // recorded time
  double simulated_time_s = 0.0; // warm-up included (for speed figures)
  double mean_speed_m_per_s = 0.0;
  double mean_stride_time_s = 0.0;
  // Peak belt deflection: the mean over recorded strides (left strike to
  // left strike) of each stride's deepest sink of the belt, the sink
  // low-passed at the gait pipeline's 5 Hz (as the lab's filtered
  // deflection reads it), so a heel-strike transient does not stand for the
  // trial; max_* is the deepest unfiltered sink of the trial.
  double peak_deflection_left_m = 0.0;
  double peak_deflection_right_m = 0.0;
  double max_deflection_left_m = 0.0;
  double max_deflection_right_m = 0.0;
  double peak_motor_power_w = 0.0;
  std::uint32_t device_faults = 0;       // latched controller faults at the end
  // Loading, GRF shape, lanes (checks.crossing_stances: stances that loaded
  // the other belt, each flagged in checks.stances), prosthetic ankle work
  // and power, CoM excursion (gait_monitor.h).
  GaitChecks checks;
};

struct SimulationResult {
  datasets::Session session;
  SimulationSummary summary;
};

// Called about once per recorded stride (strides done, strides asked).
using ProgressCallback = std::function<void(int strides_done, int strides_total)>;

// Throws std::invalid_argument if config.Validate() fails.
SimulationResult Simulate(const SimulationConfig& config, const ProgressCallback& progress = {});

}  // namespace ankletune::sim
