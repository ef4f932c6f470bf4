#include "datasets/validate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "datasets/input_error.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace fs = std::filesystem;
namespace {

// How many gaps the summary lists one by one before only counting.
constexpr size_t kMaxListedGaps = 20;

std::string Fixed(double v, int decimals) {
  char buf[400];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}

std::string Short(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

std::string Duration(const std::vector<double>& t) {
  return t.size() < 2 ? "0 s" : Fixed(t.back() - t.front(), 2) + " s";
}

std::string Rate(double declared_hz, const std::vector<double>& t) {
  return Short(declared_hz) + " Hz (measured " + Fixed(MeasuredRateHz(t), 2) + ")";
}

std::string Range(const std::vector<double>& v, double scale, const char* unit) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const double x : v) {
    if (std::isnan(x)) continue;
    lo = std::min(lo, x * scale);
    hi = std::max(hi, x * scale);
  }
  if (lo > hi) return "no values";
  return Fixed(lo, 3) + ".." + Fixed(hi, 3) + " " + unit;
}

std::string Terrain(double k_n_per_m) {
  return std::isinf(k_n_per_m) ? "rigid" : Short(units::NPerMToKnPerM(k_n_per_m)) + " kN/m";
}

void ListGaps(const std::vector<MarkerGap>& gaps, std::string* out) {
  for (size_t i = 0; i < gaps.size() && i < kMaxListedGaps; ++i) {
    const MarkerGap& g = gaps[i];
    *out += "      " + g.marker + " at " + Fixed(g.start_time_s, 3) + " s (frame " +
            std::to_string(g.start_frame) + "), " + std::to_string(g.length_frames) +
            " frames\n";
  }
  if (gaps.size() > kMaxListedGaps) {
    *out += "      ... " + std::to_string(gaps.size() - kMaxListedGaps) + " more\n";
  }
}

}  // namespace

double MeasuredRateHz(const std::vector<double>& time_s) {
  if (time_s.size() < 2) return 0.0;
  std::vector<double> steps(time_s.size() - 1);
  for (size_t i = 1; i < time_s.size(); ++i) steps[i - 1] = time_s[i] - time_s[i - 1];
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  return 1.0 / steps[steps.size() / 2];
}

std::string SummarizeSession(const fs::path& dir, const Session& s) {
  const SessionMeta& m = s.meta;
  std::string out = "session " + dir.string() + ": OK\n";
  out += "  subject " + m.subject.id + ", " + Short(m.subject.mass_kg) + " kg, leg " +
         Short(m.subject.leg_length_m) + " m, prosthesis " +
         ToString(m.subject.prosthetic_side) + "\n";
  out += std::string("  controller ") + ToString(m.controller.kind);
  if (m.controller.kind == ControllerKind::kAdmittance) {
    out += ", K_d " + Short(units::NmPerRadToNmPerDeg(m.controller.k_d_nm_per_rad)) +
           " N·m/deg, K " + Short(m.controller.feedback_gain_k) + ", B_d " +
           Short(units::NmsPerRadToNmsPerDeg(m.controller.b_d_nms_per_rad)) + " N·m·s/deg";
  }
  out += "; terrain left " + Terrain(m.terrain.k_left_n_per_m) + ", right " +
         Terrain(m.terrain.k_right_n_per_m) + "; speed " + Short(m.speed_m_per_s) +
         " m/s; source " + m.source + "\n";
  if (s.prosthesis.size() > 0) {
    out += "  prosthesis.csv: " + std::to_string(s.prosthesis.size()) + " samples, " +
           Duration(s.prosthesis.time_s) + ", " + Rate(m.prosthesis_rate_hz, s.prosthesis.time_s) +
           ", 4 channels (ankle angle " + Range(s.prosthesis.ankle_angle_rad, units::kDegPerRad, "deg") +
           ", motor position, ankle moment " + Range(s.prosthesis.ankle_moment_nm, 1.0, "N·m") +
           ", tibia gyro)\n";
  } else {
    out += "  prosthesis.csv: none\n";
  }
  out += "  markers.csv: " + std::to_string(s.markers.size()) + " frames, " +
         Duration(s.markers.time_s) + ", " + Rate(m.marker_rate_hz, s.markers.time_s) + ", " +
         std::to_string(s.markers.markers.size()) + " markers (" +
         std::to_string(3 * s.markers.markers.size()) + " channels):";
  for (const auto& mk : s.markers.markers) out += " " + mk.name;
  out += "\n";
  if (s.cop.size() > 0) {
    out += "  cop.csv: " + std::to_string(s.cop.size()) + " samples, " + Duration(s.cop.time_s) +
           ", " + Rate(m.cop_rate_hz, s.cop.time_s) + ", 6 channels\n";
  } else {
    out += "  cop.csv: no force data\n";
  }
  if (!s.recorded_events.empty()) {
    out += "  events.csv: " + std::to_string(s.recorded_events.size()) + " events\n";
  }
  const GapReport& g = s.marker_gaps;
  out += "  marker gaps: " + std::to_string(g.filled.size()) + " filled (" +
         std::to_string(g.frames_filled()) + " frames), " + std::to_string(g.left.size()) +
         " left as NaN (" + std::to_string(g.frames_left()) + " frames)\n";
  if (!g.filled.empty()) {
    out += "    filled:\n";
    ListGaps(g.filled, &out);
  }
  if (!g.left.empty()) {
    out += "    left (strides touching them are excluded from analysis):\n";
    ListGaps(g.left, &out);
  }
  return out;
}

std::string SummarizeSweep(const fs::path& path, const CalibrationSweep& sweep,
                           const SweepReadReport& report) {
  std::vector<double> time;
  for (const double t : sweep.time_s) {
    if (!std::isnan(t)) time.push_back(t);
  }
  std::string out = "calibration sweep " + path.string() + ": OK\n";
  out += "  " + std::to_string(report.rows) + " rows, " + Duration(time) + ", " +
         Fixed(MeasuredRateHz(time), 2) + " Hz (measured)\n";
  out += "  motor position " + Range(sweep.motor_position_m, 1e3, "mm") + ", ankle angle " +
         Range(sweep.ankle_angle_rad, units::kDegPerRad, "deg") + ", moment " +
         Range(sweep.moment_nm, 1.0, "N·m") + "\n";
  out += std::string("  branch column: ") + (report.has_branch ? "yes" : "no") + "\n";
  out += "  NaN rows (skipped by the fit): " + std::to_string(report.nan_rows);
  if (!report.nan_row_lines.empty()) {
    out += " (lines";
    for (size_t i = 0; i < report.nan_row_lines.size() && i < kMaxListedGaps; ++i) {
      out += " " + std::to_string(report.nan_row_lines[i]);
    }
    if (report.nan_rows > kMaxListedGaps) out += " ...";
    out += ")";
  }
  out += "\n";
  return out;
}

std::string ValidatePath(const fs::path& path, const ValidateOptions& options) {
  if (!fs::exists(path)) throw InputError(path.string() + ": no such file or directory");
  if (fs::is_directory(path)) {
    return SummarizeSession(path, ReadSession(path, options.session));
  }
  if (path.filename() == "session.toml") {
    const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
    return SummarizeSession(dir, ReadSession(dir, options.session));
  }
  if (path.extension() == ".csv") {
    SweepReadReport report;
    const CalibrationSweep sweep = ReadSweep(path, &report, options.sweep);
    return SummarizeSweep(path, sweep, report);
  }
  throw InputError(path.string() +
                   ": expected a session directory, its session.toml, or a sweep .csv file");
}

}  // namespace ankletune::datasets
