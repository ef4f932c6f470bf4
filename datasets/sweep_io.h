// Reading and writing a bench calibration sweep CSV (datasets/sweep.h).
//
// Columns: time_s, motor_position_mm, ankle_angle_deg, moment_nm and
// optionally branch (loading | unloading | empty). Held in SI.
//
//   SweepReadReport report;
//   CalibrationSweep sweep = ReadSweep("calibration_sweep.csv", &report);
//   // report.nan_rows rows have a NaN in some column; they are kept as NaN
//   // (the LUT fitter skips and counts them), not an error.
//
// Errors (InputError, naming file:line and column): a missing file or
// column, a column with the wrong unit suffix, a non-numeric cell, an
// unknown branch value, time stamps that do not increase (among the rows
// that have one), fewer than min_rows rows with all values present.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "datasets/sweep.h"

namespace ankletune::datasets {

struct SweepReadReport {
  size_t rows = 0;
  size_t nan_rows = 0;                 // rows with at least one NaN value
  std::vector<size_t> nan_row_lines;   // their 1-based file lines (first 100)
  bool has_branch = false;             // the file had a branch column
};

struct SweepReadOptions {
  size_t min_rows = 10;  // complete (NaN-free) rows required
};

CalibrationSweep ReadSweep(const std::filesystem::path& path,
                           SweepReadReport* report = nullptr,
                           const SweepReadOptions& options = {});

// Atomic (WriteFileAtomic). Writes the branch column only when some row's
// branch is known.
void WriteSweep(const std::filesystem::path& path, const CalibrationSweep& sweep);
std::string FormatSweepCsv(const CalibrationSweep& sweep);

}  // namespace ankletune::datasets
