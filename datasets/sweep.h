// A bench calibration sweep: motor position and ankle angle against the
// moment a load cell measures (input of ident/'s LUT fit).
//
// File (CSV, header required): time_s, motor_position_mm, ankle_angle_deg,
// moment_nm, and optionally branch (loading | unloading). Held here in SI.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace ankletune::datasets {

enum class SweepBranch : int8_t { kUnknown = 0, kLoading = 1, kUnloading = -1 };

struct CalibrationSweep {
  std::vector<double> time_s;
  std::vector<double> motor_position_m;
  std::vector<double> ankle_angle_rad;
  std::vector<double> moment_nm;
  std::vector<SweepBranch> branch;  // same length; kUnknown when not in the file
  std::string source;               // file it came from, for messages
  size_t size() const { return time_s.size(); }
};

}  // namespace ankletune::datasets
