// The paper's preprocessing, every parameter in one place (Methods):
//   kinematics (markers)          4th-order Butterworth 5 Hz, zero phase
//   prosthesis angle and moment   2nd-order Butterworth 5 Hz, zero phase
//   ankle angular velocity        first difference, then 2nd-order 5 Hz
//   force mat (CoP, force)        upsampled 65 -> 100 Hz linearly, then
//                                 CoP moving average of 10 samples
//   CoM for Lyapunov exponents    2nd-order Butterworth 10 Hz (gait/com*)
// Filtering skips NaN runs (marker gaps): each finite run is filtered alone.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "datasets/session.h"

namespace ankletune::gait {

struct FilterSpec {
  int order = 2;
  double cutoff_hz = 5.0;
};

struct PipelineParameters {
  FilterSpec kinematics{4, 5.0};
  FilterSpec prosthesis{2, 5.0};          // angle and moment
  FilterSpec ankle_velocity{2, 5.0};      // after the first difference
  FilterSpec com_for_lyapunov{2, 10.0};
  size_t cop_moving_average = 10;
  double force_mat_resample_hz = 100.0;
  // Also filter the upsampled vertical force with the CoP moving average
  // (off: events use the interpolated force itself).
  bool smooth_force = false;
  bool IsValid(std::string* error) const;
};

struct PreprocessedSession {
  const datasets::Session* source = nullptr;  // not owned
  // Prosthesis log (empty if the session has none).
  std::vector<double> prosthesis_time_s;
  std::vector<double> ankle_angle_rad;        // filtered
  std::vector<double> ankle_moment_nm;        // filtered
  std::vector<double> ankle_velocity_rad_per_s;  // diff then filtered
  std::vector<double> ankle_moment_raw_nm;    // for onset detection
  // Markers, filtered, same order as source->markers.markers.
  std::vector<double> marker_time_s;
  std::vector<datasets::MarkerTrajectory> markers;
  // Force mat on the resampled clock.
  std::vector<double> cop_time_s;
  datasets::FootCop cop[2];                   // 0 left, 1 right
  bool has_force = false;
  PipelineParameters parameters;

  // Filtered marker for a role (through the session's marker map); nullptr
  // if absent.
  const datasets::MarkerTrajectory* MarkerForRole(const std::string& role) const;
};

// Throws datasets::InputError for invalid parameters or a series too short
// to filter.
PreprocessedSession Preprocess(const datasets::Session& session,
                               const PipelineParameters& parameters = {});

}  // namespace ankletune::gait
