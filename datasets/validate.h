// `ankletune validate`: read a session directory or a calibration sweep CSV
// with every check of datasets/session_io.h and datasets/sweep_io.h, and
// summarise what is in it. Writes nothing.
//
//   std::string summary = ValidatePath("trials/S1_AC_63");  // throws InputError
//
// The summary lists, per file: samples, duration, rate from session.toml and
// measured from time_s, channels; marker gaps filled and left (marker, start
// time, length); for a sweep: rows, NaN rows and their first lines, ranges.
#pragma once

#include <filesystem>
#include <string>

#include "datasets/session.h"
#include "datasets/session_io.h"
#include "datasets/sweep.h"
#include "datasets/sweep_io.h"

namespace ankletune::datasets {

struct ValidateOptions {
  SessionReadOptions session;
  SweepReadOptions sweep;
};

// A directory (or its session.toml) is read as a session, a .csv file as a
// calibration sweep; anything else is an InputError.
std::string ValidatePath(const std::filesystem::path& path, const ValidateOptions& options = {});

std::string SummarizeSession(const std::filesystem::path& dir, const Session& session);
std::string SummarizeSweep(const std::filesystem::path& path, const CalibrationSweep& sweep,
                           const SweepReadReport& report);

// Sampling rate from the median step of a time column (0 if < 2 samples).
double MeasuredRateHz(const std::vector<double>& time_s);

}  // namespace ankletune::datasets
