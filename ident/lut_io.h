// Files of a LUT fit (issue 4) and loading the tables back for the device.
//
// WriteLutOutputs(dir, result) builds, through datasets::AtomicDirectory (so
// a failure leaves no partial directory):
//   lut.json        all three tables with axes, units, LUT1 standard errors
//                   and coverage, LUT2/LUT3 extrapolation flags
//   lut1.csv        motor_position_mm, ankle_angle_deg, moment_nm, std_err_nm, covered
//   lut2.csv        motor_position_mm, ankle_angle_deg
//   lut3.csv        ankle_angle_deg, moment_nm, motor_position_mm
//   fit_report.json n_samples, n_outliers, rms_nm, mae_nm, cv_rms_nm,
//                   smoothness_weight, min_dM_dx (N·m/mm), hysteresis_gap_nm,
//                   inversion_max_err_nm and the CV curve, domain, timings;
//                   "inversion_error": the LUT3 round trip on a grid of
//                   LUT3's nodes and midpoints (ident/fit_report_inversion.h):
//                   axes ankle_angle_deg / moment_nm as AXIS, and per point
//                   recovered_motor_position_mm (LUT3, cubic),
//                   true_motor_position_mm (root of S = M), position_err_mm,
//                   moment_err_nm (S(recovered) - M), in_range; the true and
//                   error values are null where the root is outside the
//                   motor range; max_abs_position_err_mm, max_abs_moment_err_nm
// Tidy long format, one grid node a row, x-major (row k = ix * ny + iy, the
// controllers/ values[] order). Every JSON carries "tool_version" and the
// inputs' FNV-1a hashes. Files speak mm, deg, N·m; the tables are SI floats.
//
// lut.json format (version 1): {"format": "ankletune-lut", "format_version": 1,
//   "lut1": {"x": AXIS(motor_position_mm), "y": AXIS(ankle_angle_deg),
//            "moment_nm": [...], "std_err_nm": [...], "covered": [...]},
//   "lut2": {"x": AXIS(motor_position_mm), "ankle_angle_deg": [...], "extrapolated": [...]},
//   "lut3": {"x": AXIS(ankle_angle_deg), "y": AXIS(moment_nm),
//            "motor_position_mm": [...], "extrapolated": [...]}, ...}
// with AXIS = {"quantity", "min", "step", "count"} in the quantity's unit.
#pragma once

#include <filesystem>
#include <string>

#include "controllers/lut.h"
#include "ident/lut_fit.h"

namespace ankletune::ident {

struct LutTables {
  controllers::Lut2d lut1{};  // moment_nm(motor_position_m, ankle_angle_rad)
  controllers::Lut1d lut2{};  // ankle_angle_rad(motor_position_m), M = 0
  controllers::Lut2d lut3{};  // motor_position_m(ankle_angle_rad, moment_nm)
};

void WriteLutOutputs(const std::filesystem::path& dir, const LutFitResult& result);

// The file contents WriteLutOutputs writes (exposed for tests and tools).
std::string FormatLutJson(const LutFitResult& result);
std::string FormatFitReportJson(const LutFitResult& result);
std::string FormatLut1Csv(const LutFitResult& result);
std::string FormatLut2Csv(const LutFitResult& result);
std::string FormatLut3Csv(const LutFitResult& result);

// Reads lut.json back into the controllers/ tables (SI). Throws
// datasets::InputError naming the file and field on a missing or malformed
// field, a wrong format tag, or an axis/value count that does not fit.
LutTables LoadLutJson(const std::filesystem::path& path);

}  // namespace ankletune::ident
