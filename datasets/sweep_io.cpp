#include "datasets/sweep_io.h"

#include <cmath>
#include <cstdio>
#include <limits>

#include "datasets/atomic_file.h"
#include "datasets/csv_table.h"
#include "datasets/input_error.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

constexpr size_t kMaxReportedLines = 100;
constexpr int kTimeDecimals = 6;
constexpr int kMmDecimals = 4;
constexpr int kDegDecimals = 4;
constexpr int kNmDecimals = 4;

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

// The column stem_unit, or "wrong unit" when the stem comes with another
// suffix (motor_position_m), or "missing column".
const std::vector<double>& Require(const CsvTable& t, const std::string& stem,
                                   const std::string& unit) {
  const std::string name = stem + "_" + unit;
  if (t.ColumnIndex(name) >= 0) return t.Column(name);
  for (size_t i = 0; i < t.header.size(); ++i) {
    const std::string& h = t.header[i];
    if (h.compare(0, stem.size() + 1, stem + "_") == 0) {
      throw InputError(t.path + ":" + std::to_string(t.header_line) + ": column " +
                       std::to_string(i + 1) + " '" + h + "': unit '" +
                       h.substr(stem.size() + 1) + "', expected '" + unit + "' (column '" +
                       name + "')");
    }
  }
  return t.Column(name);
}

}  // namespace

CalibrationSweep ReadSweep(const std::filesystem::path& path, SweepReadReport* report,
                           const SweepReadOptions& options) {
  CsvReadOptions csv;
  csv.text_columns = {"branch"};
  const CsvTable t = ReadCsv(path, csv);
  const auto& time = Require(t, "time", "s");
  const auto& motor = Require(t, "motor_position", "mm");
  const auto& angle = Require(t, "ankle_angle", "deg");
  const auto& moment = Require(t, "moment", "nm");
  const bool has_branch = t.ColumnIndex("branch") >= 0;

  CalibrationSweep sweep;
  sweep.source = path.string();
  const size_t n = t.rows();
  sweep.time_s = time;
  sweep.motor_position_m.resize(n);
  sweep.ankle_angle_rad.resize(n);
  sweep.moment_nm = moment;
  sweep.branch.assign(n, SweepBranch::kUnknown);

  SweepReadReport r;
  r.rows = n;
  r.has_branch = has_branch;
  size_t complete = 0;
  double last_time = -std::numeric_limits<double>::infinity();
  size_t last_time_line = 0;
  for (size_t i = 0; i < n; ++i) {
    sweep.motor_position_m[i] = units::MmToM(motor[i]);
    sweep.ankle_angle_rad[i] = units::DegToRad(angle[i]);
    if (has_branch) {
      const std::string& b = t.TextColumn("branch")[i];
      if (b == "loading") {
        sweep.branch[i] = SweepBranch::kLoading;
      } else if (b == "unloading") {
        sweep.branch[i] = SweepBranch::kUnloading;
      } else if (!b.empty()) {
        throw InputError(t.Where(i) + ": column 'branch': '" + b +
                         "', expected 'loading', 'unloading' or empty");
      }
    }
    const bool nan_row =
        std::isnan(time[i]) || std::isnan(motor[i]) || std::isnan(angle[i]) ||
        std::isnan(moment[i]);
    if (nan_row) {
      ++r.nan_rows;
      if (r.nan_row_lines.size() < kMaxReportedLines) r.nan_row_lines.push_back(t.line_of_row[i]);
    } else {
      ++complete;
    }
    if (!std::isnan(time[i])) {
      if (!std::isfinite(time[i]) || time[i] <= last_time) {
        throw InputError(t.Where(i) + ": column 'time_s': time stamp " + Num(time[i]) +
                         (std::isfinite(time[i]) ? " not after " + Num(last_time) + " (line " +
                                                       std::to_string(last_time_line) + ")"
                                                 : std::string()) +
                         ", expected increasing finite time stamps");
      }
      last_time = time[i];
      last_time_line = t.line_of_row[i];
    }
  }
  if (complete < options.min_rows) {
    throw InputError(t.path + ": " + std::to_string(complete) +
                     " complete rows (without NaN) of " + std::to_string(n) +
                     ", expected at least " + std::to_string(options.min_rows));
  }
  if (report) *report = r;
  return sweep;
}

std::string FormatSweepCsv(const CalibrationSweep& sweep) {
  const size_t n = sweep.size();
  std::vector<double> motor_mm(n), angle_deg(n);
  for (size_t i = 0; i < n; ++i) {
    motor_mm[i] = units::MToMm(sweep.motor_position_m.at(i));
    angle_deg[i] = units::RadToDeg(sweep.ankle_angle_rad.at(i));
  }
  CsvWriter w;
  w.Add("time_s", sweep.time_s, kTimeDecimals)
      .Add("motor_position_mm", motor_mm, kMmDecimals)
      .Add("ankle_angle_deg", angle_deg, kDegDecimals)
      .Add("moment_nm", sweep.moment_nm, kNmDecimals);
  bool any_branch = false;
  for (const auto b : sweep.branch) any_branch = any_branch || b != SweepBranch::kUnknown;
  if (any_branch) {
    std::vector<std::string> branch(n);
    for (size_t i = 0; i < n; ++i) {
      const SweepBranch b = sweep.branch.at(i);
      branch[i] = b == SweepBranch::kLoading     ? "loading"
                  : b == SweepBranch::kUnloading ? "unloading"
                                                 : "";
    }
    w.AddText("branch", branch);
  }
  return w.Format();
}

void WriteSweep(const std::filesystem::path& path, const CalibrationSweep& sweep) {
  WriteFileAtomic(path, FormatSweepCsv(sweep));
}

}  // namespace ankletune::datasets
