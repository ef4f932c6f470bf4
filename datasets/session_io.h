// Reading, validating and writing a session directory (DESIGN.md, "Data
// model"; schema in datasets/README.md).
//
//   Session s = ReadSession("trials/S1_AC_63");   // throws InputError
//   WriteSession("out/S1_AC_63", s);              // atomic: all files or none
//
// Files (units in column names, converted to SI with datasets/units.h):
//   session.toml    required
//   prosthesis.csv  time_s, ankle_angle_deg, motor_position_mm,
//                   ankle_moment_nm, tibia_gyro_deg_per_s; required unless
//                   [controller] kind = "none"
//   markers.csv     time_s, <name>_x_mm, <name>_y_mm, <name>_z_mm ...; required
//   cop.csv         time_s, left_cop_ml_mm, left_cop_ap_mm, left_force_vt_n,
//                   right_cop_ml_mm, right_cop_ap_mm, right_force_vt_n;
//                   required (a header-only file means "no force data")
//   events.csv      time_s, side (left|right), kind (foot_strike|toe_off);
//                   optional
//
// Validation (each an InputError naming file, line, column, value and what
// was expected): a missing file or column, a non-numeric cell, an empty cell
// where a value is required, non-increasing or duplicated time stamps, a
// sampling rate (median step of time_s) that disagrees with session.toml, a
// column whose unit suffix is not the expected one (ankle_angle_rad where
// ankle_angle_deg is expected), fewer than min_samples rows, a session.toml
// with an unknown key, a wrong type or an out-of-range value.
// Marker gaps are filled (datasets/gap_fill.h) and reported in
// Session::marker_gaps.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>

#include "datasets/session.h"

namespace ankletune::datasets {

struct SessionReadOptions {
  // Marker gaps up to this many frames are filled by cubic interpolation;
  // longer ones stay NaN and are reported. 0 disables filling.
  size_t max_gap_frames = 10;
  // Allowed relative difference between the rate in session.toml and the
  // rate measured from time_s.
  double rate_tolerance = 0.02;
  // Fewest rows each time series must have (a stride at 100 Hz is ~150).
  size_t min_samples = 10;

  bool IsValid(std::string* error) const;
};

Session ReadSession(const std::filesystem::path& dir,
                    const SessionReadOptions& options = {});

// Writes session.toml, prosthesis.csv (if non-empty), markers.csv, cop.csv
// and events.csv (if any) into `dir` through an AtomicDirectory: an existing
// directory is replaced only when everything was written.
void WriteSession(const std::filesystem::path& dir, const Session& session);

// session.toml alone (validated; throws InputError "file:line:col: ...").
SessionMeta ReadSessionMeta(const std::filesystem::path& toml);
SessionMeta ParseSessionMeta(const std::string& toml_text, const std::string& name);
std::string FormatSessionMeta(const SessionMeta& meta);

// The individual files, for importers and tests. Each validates as above
// (without the rate check, which needs session.toml: pass expected_rate_hz
// <= 0 to skip it).
ProsthesisLog ReadProsthesisCsv(const std::filesystem::path& path,
                                double expected_rate_hz,
                                const SessionReadOptions& options = {},
                                bool device_log = true);
MarkerSet ReadMarkersCsv(const std::filesystem::path& path, double expected_rate_hz,
                         const SessionReadOptions& options = {});
CopTrack ReadCopCsv(const std::filesystem::path& path, double expected_rate_hz,
                    const SessionReadOptions& options = {});
std::vector<GaitEvent> ReadEventsCsv(const std::filesystem::path& path);

std::string FormatProsthesisCsv(const ProsthesisLog& log);
std::string FormatMarkersCsv(const MarkerSet& markers);
std::string FormatCopCsv(const CopTrack& cop);
std::string FormatEventsCsv(const std::vector<GaitEvent>& events);

}  // namespace ankletune::datasets
