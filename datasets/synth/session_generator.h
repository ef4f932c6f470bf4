// A kinematic walking session with known ground truth, built from prescribed
// gait cycles (no physics; independent of sim/): treadmill walking at
// speed_m_per_s with known foot strikes and toe-offs per foot, pelvis
// markers LASI RASI LPSI RPSI around a CoM that sways mediolaterally at the
// stride frequency and anteroposteriorly / vertically at twice it, heel and
// toe markers (LHEE RHEE LTOE RTOE), the force mat's per-foot vertical force
// and CoP at cop_rate_hz, and a prosthesis log at prosthesis_rate_hz whose
// ankle moment obeys a known moment-angle relation during stance:
//
//   M(s) = K · (q(s) - q_ref) · min(1, s / 0.03)   for s <= 0.95,
//   M(s) = M(0.95) · (1 - s) / 0.05                for s > 0.95,
// with s the stance progress 0..1 (moment fades in from zero at the foot
// strike and runs down to zero at toe-off, linearly in time),
//
// so the quasi-stiffness dM/dq is exactly K over 3-95 % of stance (the
// paper's window 20-85 % lies well inside). Stride time, stance fraction,
// angle amplitude and offset vary from stride to stride; markers can carry
// noise and unfilled gaps. Everything is seeded.
//
//   SessionGeneratorOptions o;  o.strides = 200;  o.seed = 3;
//   GeneratedSession g = GenerateSession(o);
//   g.session           // datasets::Session, SI units
//   g.truth.foot_strike_s[0]   // left foot strikes, s
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "datasets/session.h"

namespace ankletune::datasets::synth {

struct SessionGeneratorOptions {
  unsigned seed = 1;
  size_t strides = 200;             // left strides fully inside the recording
  double lead_in_s = 0.8;           // recording time before the first left strike
  double stride_time_s = 1.47;
  double stride_time_cv = 0.02;     // stride-to-stride coefficient of variation
  double stance_fraction = 0.6;
  double stance_fraction_sd = 0.005;
  double speed_m_per_s = 0.65;
  double pelvis_width_m = 0.25;     // ASIS to ASIS
  double pelvis_height_m = 0.95;
  double ml_sway_m = 0.025;         // CoM amplitude at the stride frequency
  double ap_sway_m = 0.01;          // at twice the stride frequency
  double vt_sway_m = 0.02;          // at twice the stride frequency
  double step_width_m = 0.18;
  double foot_length_m = 0.2;       // heel to toe marker
  double body_mass_kg = 59.0;
  Side prosthetic_side = Side::kLeft;
  ControllerKind controller = ControllerKind::kTibia;
  double k_d_nm_per_rad = 0.0;      // stored in the meta for AC sessions
  // Known moment-angle relation of the prosthetic ankle.
  double quasi_stiffness_nm_per_rad = 5.0 * 57.29577951308232;  // 5 N·m/deg
  double stiffness_cv = 0.0;        // per-stride variation of K
  double moment_reference_angle_rad = -12.0 * 0.017453292519943295;
  double angle_amplitude_cv = 0.04; // per-stride scale of the angle profile
  double angle_offset_sd_rad = 0.5 * 0.017453292519943295;
  // Measurement noise (standard deviations).
  double marker_noise_m = 0.0005;
  double angle_noise_rad = 0.1 * 0.017453292519943295;
  double moment_noise_nm = 0.3;
  double force_noise_n = 2.0;
  double cop_noise_m = 0.001;
  // Unfilled gaps (NaN) in the prosthetic side's heel marker.
  size_t marker_gaps = 0;
  double marker_gap_s = 0.3;
  double prosthesis_rate_hz = 100.0;
  double marker_rate_hz = 100.0;
  double cop_rate_hz = 65.0;
  bool include_prosthesis = true;
  bool include_force_mat = true;
  bool record_events = false;       // copy the true events into recorded_events
  bool IsValid(std::string* error) const;
};

struct GroundTruth {
  // Indexed by Side (0 left, 1 right); events inside the recording, sorted.
  std::vector<double> foot_strike_s[2];
  std::vector<double> toe_off_s[2];
  double quasi_stiffness_nm_per_rad = 0.0;   // mean K over strides
  std::vector<std::pair<double, double>> gap_intervals_s;  // marker gaps
  std::string gap_marker;                    // marker carrying the gaps
};

struct GeneratedSession {
  Session session;
  GroundTruth truth;
};

// Throws datasets::InputError naming the first invalid option.
GeneratedSession GenerateSession(const SessionGeneratorOptions& options = {});

}  // namespace ankletune::datasets::synth
