// Session directory CSV files: validation on the way in, SI conversion
// (datasets/units.h), and the writers.
#include "datasets/session_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "datasets/atomic_file.h"
#include "datasets/csv_table.h"
#include "datasets/gap_fill.h"
#include "datasets/input_error.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace fs = std::filesystem;
namespace {

// Decimals written per unit: finer than any sensor here resolves
// (0.1 mdeg, 1 µm, 0.1 mN·m, 10 mN, 1 µs).
constexpr int kTimeDecimals = 6;
constexpr int kDegDecimals = 4;
constexpr int kMmDecimals = 3;
constexpr int kNmDecimals = 4;
constexpr int kForceDecimals = 2;
constexpr int kGyroDecimals = 3;

std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

std::string Fixed2(double v) {
  char buf[400];
  std::snprintf(buf, sizeof(buf), "%.2f", v);
  return buf;
}

// An expected column: its stem (what it measures) and unit suffix.
struct ColumnSpec {
  const char* stem;
  const char* unit;
  std::string name() const { return std::string(stem) + "_" + unit; }
};

// The column `spec`, or an InputError: "wrong unit" when a column with the
// same stem but another unit suffix exists, otherwise "missing column".
const std::vector<double>& RequireColumn(const CsvTable& t, const ColumnSpec& spec) {
  const std::string name = spec.name();
  if (t.ColumnIndex(name) >= 0) return t.Column(name);
  const std::string stem = std::string(spec.stem) + "_";
  for (size_t i = 0; i < t.header.size(); ++i) {
    const std::string& h = t.header[i];
    if (h.compare(0, stem.size(), stem) == 0) {
      throw InputError(t.path + ":" + std::to_string(t.header_line) + ": column " +
                       std::to_string(i + 1) + " '" + h + "': unit '" +
                       h.substr(stem.size()) + "', expected '" + spec.unit + "' (column '" +
                       name + "')");
    }
  }
  return t.Column(name);  // throws "missing column"
}

// time_s: enough rows, strictly increasing, and (when expected_rate_hz > 0)
// a median step matching the rate of session.toml.
void CheckTime(const CsvTable& t, const std::vector<double>& time,
               double expected_rate_hz, const std::string& rate_key,
               const SessionReadOptions& options) {
  if (t.rows() < options.min_samples) {
    throw InputError(t.path + ": " + std::to_string(t.rows()) + " samples, expected at least " +
                     std::to_string(options.min_samples));
  }
  for (size_t i = 0; i < time.size(); ++i) {
    if (!std::isfinite(time[i])) {
      throw InputError(t.Where(i) + ": column 'time_s': " + Num(time[i]) +
                       ", expected a finite time stamp");
    }
    if (i == 0) continue;
    if (time[i] == time[i - 1]) {
      throw InputError(t.Where(i) + ": column 'time_s': duplicated time stamp " +
                       Num(time[i]) + " (same as line " +
                       std::to_string(t.line_of_row[i - 1]) + "), expected increasing");
    }
    if (time[i] < time[i - 1]) {
      throw InputError(t.Where(i) + ": column 'time_s': time stamp " + Num(time[i]) +
                       " after " + Num(time[i - 1]) + " (line " +
                       std::to_string(t.line_of_row[i - 1]) + "), expected increasing");
    }
  }
  if (expected_rate_hz <= 0.0 || time.size() < 2) return;
  std::vector<double> steps(time.size() - 1);
  for (size_t i = 1; i < time.size(); ++i) steps[i - 1] = time[i] - time[i - 1];
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  const double rate_hz = 1.0 / steps[steps.size() / 2];
  if (std::abs(rate_hz - expected_rate_hz) > options.rate_tolerance * expected_rate_hz) {
    throw InputError(t.path + ":" + std::to_string(t.line_of_row.front()) + "-" +
                     std::to_string(t.line_of_row.back()) + ": column 'time_s': sampling rate " +
                     Fixed2(rate_hz) + " Hz (median step " + Num(1.0 / rate_hz) +
                     " s), expected " + Num(expected_rate_hz) + " Hz from session.toml [rates] " +
                     rate_key);
  }
}

std::vector<double> Scaled(const std::vector<double>& v, double (*f)(double)) {
  std::vector<double> out(v.size());
  std::transform(v.begin(), v.end(), out.begin(), f);
  return out;
}

std::vector<double> Kept(const std::vector<double>& v) { return v; }

void CheckSameLength(size_t n, size_t m, const char* what) {
  if (n != m) {
    throw std::invalid_argument(std::string("session writer: ") + what + " has " +
                                std::to_string(m) + " samples, time has " +
                                std::to_string(n));
  }
}

}  // namespace

bool SessionReadOptions::IsValid(std::string* error) const {
  if (!(rate_tolerance > 0.0 && rate_tolerance < 1.0)) {
    if (error) *error = "rate_tolerance " + Num(rate_tolerance) + ", expected in (0, 1)";
    return false;
  }
  if (min_samples < 2) {
    if (error) *error = "min_samples " + std::to_string(min_samples) + ", expected >= 2";
    return false;
  }
  return true;
}

ProsthesisLog ReadProsthesisCsv(const fs::path& path, double expected_rate_hz,
                                const SessionReadOptions& options, bool device_log) {
  CsvReadOptions csv;
  if (device_log) {
    csv.allow_empty_cells = false;  // the device logs every sample
  } else {
    // A biological ankle (controller kind "none", e.g. an imported lab
    // trial) has angle and moment but no motor or gyro: those may be empty.
    csv.columns_requiring_values = {"time_s", "ankle_angle_deg", "ankle_moment_nm"};
  }
  const CsvTable t = ReadCsv(path, csv);
  ProsthesisLog log;
  const auto& time = RequireColumn(t, {"time", "s"});
  const auto& angle = RequireColumn(t, {"ankle_angle", "deg"});
  const auto& motor = RequireColumn(t, {"motor_position", "mm"});
  const auto& moment = RequireColumn(t, {"ankle_moment", "nm"});
  const auto& gyro = RequireColumn(t, {"tibia_gyro", "deg_per_s"});
  CheckTime(t, time, expected_rate_hz, "prosthesis_hz", options);
  log.time_s = time;
  log.ankle_angle_rad = Scaled(angle, units::DegToRad);
  log.motor_position_m = Scaled(motor, units::MmToM);
  log.ankle_moment_nm = Kept(moment);
  log.tibia_gyro_rad_per_s = Scaled(gyro, units::DegToRad);
  return log;
}

MarkerSet ReadMarkersCsv(const fs::path& path, double expected_rate_hz,
                         const SessionReadOptions& options) {
  CsvReadOptions csv;
  csv.columns_requiring_values = {"time_s"};
  const CsvTable t = ReadCsv(path, csv);
  const auto& time = RequireColumn(t, {"time", "s"});

  // Every other column is <marker>_<axis>_mm; group them by marker in the
  // order they first appear.
  struct Group {
    std::string name;
    int column[3] = {-1, -1, -1};
  };
  std::vector<Group> groups;
  const std::string where = t.path + ":" + std::to_string(t.header_line);
  for (size_t i = 0; i < t.header.size(); ++i) {
    const std::string& h = t.header[i];
    if (h == "time_s") continue;
    const size_t u = h.rfind('_');
    const size_t a = u == std::string::npos || u == 0 ? std::string::npos : h.rfind('_', u - 1);
    const std::string expected = "<marker>_x_mm, <marker>_y_mm or <marker>_z_mm";
    if (a == std::string::npos || a == 0 || u - a != 2 ||
        (h[a + 1] != 'x' && h[a + 1] != 'y' && h[a + 1] != 'z')) {
      throw InputError(where + ": column " + std::to_string(i + 1) + " '" + h +
                       "': expected " + expected);
    }
    const std::string stem = h.substr(0, a);
    const std::string unit = h.substr(u + 1);
    if (unit != "mm") {
      throw InputError(where + ": column " + std::to_string(i + 1) + " '" + h + "': unit '" +
                       unit + "', expected 'mm' (column '" + stem + "_" + h[a + 1] + "_mm')");
    }
    auto g = std::find_if(groups.begin(), groups.end(),
                          [&](const Group& x) { return x.name == stem; });
    if (g == groups.end()) {
      groups.push_back(Group{stem, {-1, -1, -1}});
      g = groups.end() - 1;
    }
    g->column[h[a + 1] - 'x'] = static_cast<int>(i);
  }
  if (groups.empty()) {
    throw InputError(where + ": no marker columns (expected " +
                     std::string("<marker>_x_mm, <marker>_y_mm, <marker>_z_mm after time_s)"));
  }
  CheckTime(t, time, expected_rate_hz, "markers_hz", options);

  MarkerSet set;
  set.time_s = time;
  for (const Group& g : groups) {
    for (int k = 0; k < 3; ++k) {
      if (g.column[k] < 0) {
        t.Column(g.name + "_" + static_cast<char>('x' + k) + "_mm");  // throws
      }
    }
    MarkerTrajectory m;
    m.name = g.name;
    const auto& xs = t.columns[static_cast<size_t>(g.column[0])];
    const auto& ys = t.columns[static_cast<size_t>(g.column[1])];
    const auto& zs = t.columns[static_cast<size_t>(g.column[2])];
    m.position_m.resize(t.rows());
    for (size_t r = 0; r < t.rows(); ++r) {
      m.position_m[r] = Vec3{units::MmToM(xs[r]), units::MmToM(ys[r]), units::MmToM(zs[r])};
    }
    set.markers.push_back(std::move(m));
  }
  return set;
}

CopTrack ReadCopCsv(const fs::path& path, double expected_rate_hz,
                    const SessionReadOptions& options) {
  CsvReadOptions csv;
  csv.columns_requiring_values = {"time_s"};  // CoP of an unloaded foot is empty
  const CsvTable t = ReadCsv(path, csv);
  const auto& time = RequireColumn(t, {"time", "s"});
  CopTrack cop;
  const auto foot = [&](const char* side, FootCop* f) {
    const std::string s(side);
    const std::string ml = s + "_cop_ml", ap = s + "_cop_ap", vt = s + "_force_vt";
    f->cop_ml_m = Scaled(RequireColumn(t, {ml.c_str(), "mm"}), units::MmToM);
    f->cop_ap_m = Scaled(RequireColumn(t, {ap.c_str(), "mm"}), units::MmToM);
    f->force_vt_n = Kept(RequireColumn(t, {vt.c_str(), "n"}));
  };
  foot("left", &cop.left);
  foot("right", &cop.right);
  // A header-only cop.csv is a session without force data.
  if (t.rows() > 0) CheckTime(t, time, expected_rate_hz, "cop_hz", options);
  cop.time_s = time;
  return cop;
}

std::vector<GaitEvent> ReadEventsCsv(const fs::path& path) {
  CsvReadOptions csv;
  csv.allow_empty_cells = false;
  csv.text_columns = {"side", "kind"};
  const CsvTable t = ReadCsv(path, csv);
  const auto& time = RequireColumn(t, {"time", "s"});
  const auto& side = t.TextColumn("side");
  const auto& kind = t.TextColumn("kind");
  std::vector<GaitEvent> events;
  for (size_t r = 0; r < t.rows(); ++r) {
    GaitEvent e;
    e.time_s = time[r];
    if (!std::isfinite(e.time_s)) {
      throw InputError(t.Where(r) + ": column 'time_s': " + Num(time[r]) +
                       ", expected a finite time");
    }
    if (side[r] == "left") {
      e.side = Side::kLeft;
    } else if (side[r] == "right") {
      e.side = Side::kRight;
    } else {
      throw InputError(t.Where(r) + ": column 'side': '" + side[r] +
                       "', expected 'left' or 'right'");
    }
    if (kind[r] == "foot_strike") {
      e.kind = EventKind::kFootStrike;
    } else if (kind[r] == "toe_off") {
      e.kind = EventKind::kToeOff;
    } else {
      throw InputError(t.Where(r) + ": column 'kind': '" + kind[r] +
                       "', expected 'foot_strike' or 'toe_off'");
    }
    events.push_back(e);
  }
  return events;
}

Session ReadSession(const fs::path& dir, const SessionReadOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("session read options: " + why);
  if (!fs::is_directory(dir)) {
    throw InputError(dir.string() + ": " +
                     (fs::exists(dir) ? "not a directory" : "no such session directory"));
  }
  Session s;
  s.meta = ReadSessionMeta(dir / "session.toml");

  const fs::path prosthesis = dir / "prosthesis.csv";
  if (fs::exists(prosthesis)) {
    s.prosthesis = ReadProsthesisCsv(prosthesis, s.meta.prosthesis_rate_hz, options,
                                     s.meta.controller.kind != ControllerKind::kNone);
  } else if (s.meta.controller.kind != ControllerKind::kNone) {
    throw InputError(prosthesis.string() + ": missing file (required when session.toml "
                     "[controller] kind is \"" + ToString(s.meta.controller.kind) +
                     "\"; use \"none\" for a recording without the prosthesis)");
  }
  s.markers = ReadMarkersCsv(dir / "markers.csv", s.meta.marker_rate_hz, options);
  s.cop = ReadCopCsv(dir / "cop.csv", s.meta.cop_rate_hz, options);
  const fs::path events = dir / "events.csv";
  if (fs::exists(events)) s.recorded_events = ReadEventsCsv(events);

  for (const auto& [role, name] : s.meta.marker_map) {
    if (!s.markers.Find(name)) {
      throw InputError((dir / "markers.csv").string() + ": missing columns '" + name +
                       "_x_mm', '" + name + "_y_mm', '" + name + "_z_mm' for marker role " +
                       role + " (session.toml [markers] " + role + " = \"" + name + "\")");
    }
  }

  if (options.max_gap_frames > 0) {
    GapFillOptions fill;
    fill.max_gap_frames = options.max_gap_frames;
    s.marker_gaps = FillMarkerGaps(&s.markers, fill);
  } else {
    for (const auto& m : s.markers.markers) {
      for (const auto& g : FindGaps(m, s.markers.time_s)) s.marker_gaps.left.push_back(g);
    }
  }
  return s;
}

std::string FormatProsthesisCsv(const ProsthesisLog& log) {
  const size_t n = log.size();
  CheckSameLength(n, log.ankle_angle_rad.size(), "ankle_angle_rad");
  CheckSameLength(n, log.motor_position_m.size(), "motor_position_m");
  CheckSameLength(n, log.ankle_moment_nm.size(), "ankle_moment_nm");
  CheckSameLength(n, log.tibia_gyro_rad_per_s.size(), "tibia_gyro_rad_per_s");
  CsvWriter w;
  w.Add("time_s", log.time_s, kTimeDecimals)
      .Add("ankle_angle_deg", Scaled(log.ankle_angle_rad, units::RadToDeg), kDegDecimals)
      .Add("motor_position_mm", Scaled(log.motor_position_m, units::MToMm), kMmDecimals)
      .Add("ankle_moment_nm", log.ankle_moment_nm, kNmDecimals)
      .Add("tibia_gyro_deg_per_s", Scaled(log.tibia_gyro_rad_per_s, units::RadToDeg),
           kGyroDecimals);
  return w.Format();
}

std::string FormatMarkersCsv(const MarkerSet& markers) {
  CsvWriter w;
  w.Add("time_s", markers.time_s, kTimeDecimals);
  for (const auto& m : markers.markers) {
    CheckSameLength(markers.size(), m.position_m.size(), m.name.c_str());
    std::vector<double> x(m.position_m.size()), y(x.size()), z(x.size());
    for (size_t i = 0; i < x.size(); ++i) {
      x[i] = units::MToMm(m.position_m[i].x);
      y[i] = units::MToMm(m.position_m[i].y);
      z[i] = units::MToMm(m.position_m[i].z);
    }
    w.Add(m.name + "_x_mm", std::move(x), kMmDecimals)
        .Add(m.name + "_y_mm", std::move(y), kMmDecimals)
        .Add(m.name + "_z_mm", std::move(z), kMmDecimals);
  }
  return w.Format();
}

std::string FormatCopCsv(const CopTrack& cop) {
  CsvWriter w;
  w.Add("time_s", cop.time_s, kTimeDecimals);
  const auto foot = [&](const std::string& side, const FootCop& f) {
    CheckSameLength(cop.size(), f.cop_ml_m.size(), "cop_ml_m");
    CheckSameLength(cop.size(), f.cop_ap_m.size(), "cop_ap_m");
    CheckSameLength(cop.size(), f.force_vt_n.size(), "force_vt_n");
    w.Add(side + "_cop_ml_mm", Scaled(f.cop_ml_m, units::MToMm), kMmDecimals)
        .Add(side + "_cop_ap_mm", Scaled(f.cop_ap_m, units::MToMm), kMmDecimals)
        .Add(side + "_force_vt_n", f.force_vt_n, kForceDecimals);
  };
  foot("left", cop.left);
  foot("right", cop.right);
  return w.Format();
}

std::string FormatEventsCsv(const std::vector<GaitEvent>& events) {
  std::vector<double> time;
  std::vector<std::string> side, kind;
  for (const auto& e : events) {
    time.push_back(e.time_s);
    side.emplace_back(ToString(e.side));
    kind.emplace_back(ToString(e.kind));
  }
  CsvWriter w;
  w.Add("time_s", time, kTimeDecimals).AddText("side", side).AddText("kind", kind);
  return w.Format();
}

void WriteSession(const fs::path& dir, const Session& session) {
  // Format everything first: a bad session throws before anything is created.
  const std::string toml = FormatSessionMeta(session.meta);
  const std::string prosthesis =
      session.prosthesis.size() > 0 ? FormatProsthesisCsv(session.prosthesis) : "";
  const std::string markers = FormatMarkersCsv(session.markers);
  const std::string cop = FormatCopCsv(session.cop);
  const std::string events =
      session.recorded_events.empty() ? "" : FormatEventsCsv(session.recorded_events);

  AtomicDirectory out(dir);
  WriteFileAtomic(out.staging() / "session.toml", toml);
  if (!prosthesis.empty()) WriteFileAtomic(out.staging() / "prosthesis.csv", prosthesis);
  WriteFileAtomic(out.staging() / "markers.csv", markers);
  WriteFileAtomic(out.staging() / "cop.csv", cop);
  if (!events.empty()) WriteFileAtomic(out.staging() / "events.csv", events);
  out.Commit();
}

}  // namespace ankletune::datasets
