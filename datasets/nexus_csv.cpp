#include "datasets/nexus_csv.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <vector>

#include "datasets/atomic_file.h"
#include "datasets/csv_table.h"
#include "datasets/input_error.h"
#include "datasets/number_rule.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '"')) {
    s.remove_prefix(1);
  }
  while (!s.empty() &&
         (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '"')) {
    s.remove_suffix(1);
  }
  return s;
}

class Lines {
 public:
  Lines(std::string_view text, std::string name) : text_(text), name_(std::move(name)) {}
  bool Next(std::string_view* line) {
    if (pos_ >= text_.size()) return false;
    size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    *line = text_.substr(pos_, end - pos_);
    if (!line->empty() && line->back() == '\r') line->remove_suffix(1);
    pos_ = end + 1;
    ++line_;
    return true;
  }
  // The next line split into trimmed cells; error if the file ends.
  std::vector<std::string_view> Row(const char* what) {
    std::string_view line;
    if (!Next(&line)) {
      throw InputError(name_ + ":" + std::to_string(line_ + 1) + ": end of file, expected " +
                       what);
    }
    std::vector<std::string_view> cells;
    SplitCsvLine(line, ',', &cells);
    for (auto& c : cells) c = Trim(c);
    return cells;
  }
  std::string Where(size_t column) const {
    return name_ + ":" + std::to_string(line_) + ":" + std::to_string(column + 1);
  }
  size_t line() const { return line_; }

 private:
  std::string_view text_;
  std::string name_;
  size_t pos_ = 0;
  size_t line_ = 0;
};

bool Blank(const std::vector<std::string_view>& cells) {
  for (const auto c : cells) {
    if (!c.empty()) return false;
  }
  return true;
}

std::string_view Cell(const std::vector<std::string_view>& cells, size_t i) {
  return i < cells.size() ? cells[i] : std::string_view();
}

// The rate line of a block.
double Rate(Lines& lines) {
  const auto cells = lines.Row("the frame rate");
  double rate = 0.0;
  if (!ParseCsvNumber(Cell(cells, 0), &rate) || !(rate > 0.0) || !std::isfinite(rate)) {
    throw InputError(lines.Where(0) + ": frame rate '" + std::string(Cell(cells, 0)) +
                     "', expected a positive number in Hz");
  }
  return rate;
}

// "Pat01:LAnkleAngles" -> "LAnkleAngles".
std::string StripSubject(std::string_view name) {
  const size_t colon = name.rfind(':');
  return std::string(colon == std::string_view::npos ? name : name.substr(colon + 1));
}

// The Trajectories block after its name line.
NexusTrajectories TrajectoriesBlock(Lines& lines, const std::string& name,
                                    const std::map<std::string, std::string>& marker_map) {
  std::string_view line;
  NexusTrajectories out;
  out.rate_hz = Rate(lines);

  // Marker names: each starts an X,Y,Z triplet at columns 3, 6, 9, ...
  std::vector<std::string> names;
  const auto name_cells = lines.Row("the marker name row");
  const size_t name_line = lines.line();
  for (size_t c = 0; c < name_cells.size(); ++c) {
    if (name_cells[c].empty()) continue;
    if (c < 2 || (c - 2) % 3 != 0) {
      throw InputError(lines.Where(c) + ": marker name '" + std::string(name_cells[c]) +
                       "' does not start an X,Y,Z triplet (expected names in columns 3, 6, "
                       "9, ...)");
    }
    std::string stripped = StripSubject(name_cells[c]);
    for (const auto& [role, recorded] : marker_map) {
      if (recorded == stripped) {
        stripped = role;
        break;
      }
    }
    if ((c - 2) / 3 != names.size()) {
      throw InputError(name + ":" + std::to_string(name_line) + ":" + std::to_string(c + 1) +
                       ": marker '" + std::string(name_cells[c]) +
                       "' follows an unnamed triplet (expected one name per X,Y,Z)");
    }
    for (const auto& n : names) {
      if (n == stripped) {
        throw InputError(lines.Where(c) + ": marker '" + stripped + "' appears twice");
      }
    }
    names.push_back(stripped);
  }
  if (names.empty()) {
    throw InputError(name + ":" + std::to_string(name_line) + ": no marker names");
  }

  const size_t width = 2 + 3 * names.size();
  {
    const auto cells = lines.Row("the axis row 'Frame,Sub Frame,X,Y,Z,...'");
    if (Cell(cells, 0) != "Frame" || Cell(cells, 1) != "Sub Frame") {
      throw InputError(lines.Where(0) + ": '" + std::string(Cell(cells, 0)) + "," +
                       std::string(Cell(cells, 1)) + "', expected 'Frame,Sub Frame'");
    }
    static const char* kAxes[3] = {"X", "Y", "Z"};
    for (size_t c = 2; c < width; ++c) {
      if (Cell(cells, c) != kAxes[(c - 2) % 3]) {
        throw InputError(lines.Where(c) + ": axis '" + std::string(Cell(cells, c)) +
                         "', expected '" + kAxes[(c - 2) % 3] + "' for marker '" +
                         names[(c - 2) / 3] + "'");
      }
    }
  }
  {
    const auto cells = lines.Row("the units row ',,mm,mm,mm,...'");
    for (size_t c = 2; c < width; ++c) {
      if (Cell(cells, c) != "mm") {
        throw InputError(lines.Where(c) + ": unit '" + std::string(Cell(cells, c)) +
                         "' for marker '" + names[(c - 2) / 3] + "', expected 'mm'");
      }
    }
  }

  MarkerSet& set = out.markers;
  set.markers.resize(names.size());
  for (size_t m = 0; m < names.size(); ++m) set.markers[m].name = names[m];
  double last_frame = -std::numeric_limits<double>::infinity();
  std::vector<std::string_view> cells;
  while (lines.Next(&line)) {
    cells.clear();
    SplitCsvLine(line, ',', &cells);
    for (auto& c : cells) c = Trim(c);
    if (Blank(cells)) break;  // end of the block
    for (size_t c = width; c < cells.size(); ++c) {
      if (!cells[c].empty()) {
        throw InputError(lines.Where(c) + ": value '" + std::string(cells[c]) +
                         "' beyond the last marker column (" + std::to_string(width) + ")");
      }
    }
    double frame = 0.0;
    if (!ParseCsvNumber(Cell(cells, 0), &frame) || !std::isfinite(frame) ||
        frame != std::floor(frame)) {
      throw InputError(lines.Where(0) + ": column 'Frame': '" + std::string(Cell(cells, 0)) +
                       "', expected an integer frame number");
    }
    if (frame <= last_frame) {
      throw InputError(lines.Where(0) + ": column 'Frame': frame " +
                       std::to_string(static_cast<long long>(frame)) +
                       " after frame " + std::to_string(static_cast<long long>(last_frame)) +
                       ", expected increasing");
    }
    last_frame = frame;
    set.time_s.push_back((frame - 1.0) / out.rate_hz);
    double xyz[3];
    for (size_t m = 0; m < names.size(); ++m) {
      for (size_t k = 0; k < 3; ++k) {
        const size_t c = 2 + 3 * m + k;
        if (!ParseCsvNumber(Cell(cells, c), &xyz[k])) {
          throw InputError(lines.Where(c) + ": marker '" + names[m] + "' " +
                           static_cast<char>('X' + k) + ": '" + std::string(cells[c]) +
                           "' is not a number");
        }
      }
      set.markers[m].position_m.push_back(
          Vec3{units::MmToM(xyz[0]), units::MmToM(xyz[1]), units::MmToM(xyz[2])});
    }
  }
  if (set.time_s.empty()) {
    throw InputError(name + ":" + std::to_string(lines.line()) +
                     ": no frames after the units row");
  }
  return out;
}

// SI factor and unit of a unit-row entry; false if not accepted.
bool UnitToSi(std::string_view unit, double* factor, std::string* si) {
  struct U {
    const char* in;
    double factor;
    const char* si;
  };
  static const U kUnits[] = {
      {"mm", 1e-3, "m"},        {"m", 1.0, "m"},           {"deg", units::kRadPerDeg, "rad"},
      {"rad", 1.0, "rad"},      {"N", 1.0, "N"},           {"N/kg", 1.0, "N/kg"},
      {"N.mm", 1e-3, "N·m"},    {"Nmm", 1e-3, "N·m"},      {"N.m", 1.0, "N·m"},
      {"Nm", 1.0, "N·m"},       {"N.mm/kg", 1e-3, "N·m/kg"}, {"Nmm/kg", 1e-3, "N·m/kg"},
      {"N.m/kg", 1.0, "N·m/kg"}, {"Nm/kg", 1.0, "N·m/kg"},  {"W", 1.0, "W"},
      {"W/kg", 1.0, "W/kg"},    {"V", 1.0, "V"},           {"mV", 1e-3, "V"},
      {"", 1.0, ""}};
  for (const U& u : kUnits) {
    if (unit == u.in) {
      *factor = u.factor;
      *si = u.si;
      return true;
    }
  }
  return false;
}

// A Model Outputs or Devices block after its name line: per column (from
// the third) its group (the name spanning it), component, SI unit and
// values; per row the frame and sub frame.
struct RawBlock {
  double rate_hz = 0.0;
  std::vector<std::string> group, component, unit_si;
  std::vector<std::vector<double>> values;  // [column - 2][row]
  std::vector<long long> frame, sub_frame;
  size_t name_line = 0;
};

long long IntegerCell(const Lines& lines, const std::vector<std::string_view>& cells, size_t c,
                      const char* column) {
  double v = 0.0;
  if (!ParseCsvNumber(Cell(cells, c), &v) || !std::isfinite(v) || v != std::floor(v) || v < 0) {
    throw InputError(lines.Where(c) + ": column '" + column + "': '" + std::string(Cell(cells, c)) +
                     "', expected a non-negative integer");
  }
  return static_cast<long long>(v);
}

RawBlock ReadRawBlock(Lines& lines, const std::string& name, const std::string& block) {
  RawBlock b;
  b.rate_hz = Rate(lines);
  const auto names = lines.Row("the name row");
  b.name_line = lines.line();
  for (size_t c = 0; c < std::min<size_t>(2, names.size()); ++c) {
    if (!names[c].empty()) {
      throw InputError(lines.Where(c) + ": " + block + " name '" + std::string(names[c]) +
                       "' in column " + std::to_string(c + 1) + ", expected names from column 3");
    }
  }
  if (names.size() > 2 && names[2].empty()) {
    throw InputError(lines.Where(2) + ": " + block + ": column 3 has no name (expected the first "
                     "output or device name there)");
  }
  const auto comps = lines.Row("the component row 'Frame,Sub Frame,...'");
  if (Cell(comps, 0) != "Frame" || Cell(comps, 1) != "Sub Frame") {
    throw InputError(lines.Where(0) + ": '" + std::string(Cell(comps, 0)) + "," +
                     std::string(Cell(comps, 1)) + "', expected 'Frame,Sub Frame'");
  }
  size_t width = comps.size();
  while (width > 2 && comps[width - 1].empty()) --width;
  if (width <= 2) throw InputError(lines.Where(2) + ": " + block + ": no data columns");
  for (size_t c = width; c < names.size(); ++c) {
    if (!names[c].empty()) {
      throw InputError(name + ":" + std::to_string(b.name_line) + ":" + std::to_string(c + 1) +
                       ": name '" + std::string(names[c]) + "' beyond the last column (" +
                       std::to_string(width) + ")");
    }
  }
  std::string current;
  for (size_t c = 2; c < width; ++c) {
    if (!Cell(names, c).empty()) current = std::string(Cell(names, c));
    if (comps[c].empty()) {
      throw InputError(lines.Where(c) + ": " + block + " '" + current + "': empty component name");
    }
    b.group.push_back(current);
    b.component.emplace_back(comps[c]);
  }
  const auto unit_cells = lines.Row("the units row");
  std::vector<double> factor;
  for (size_t c = 2; c < width; ++c) {
    double f = 1.0;
    std::string si;
    if (!UnitToSi(Cell(unit_cells, c), &f, &si)) {
      throw InputError(lines.Where(c) + ": unit '" + std::string(Cell(unit_cells, c)) + "' of " +
                       b.group[c - 2] + " " + b.component[c - 2] +
                       ", expected one of mm, m, deg, rad, N, N/kg, N.mm, Nmm, N.m, Nm (or per "
                       "kg), W, W/kg, V, mV, or empty");
    }
    factor.push_back(f);
    b.unit_si.push_back(si);
  }
  b.values.resize(width - 2);
  std::string_view line;
  std::vector<std::string_view> cells;
  while (lines.Next(&line)) {
    cells.clear();
    SplitCsvLine(line, ',', &cells);
    for (auto& c : cells) c = Trim(c);
    if (Blank(cells)) break;
    for (size_t c = width; c < cells.size(); ++c) {
      if (!cells[c].empty()) {
        throw InputError(lines.Where(c) + ": value '" + std::string(cells[c]) +
                         "' beyond the last column (" + std::to_string(width) + ")");
      }
    }
    const long long f = IntegerCell(lines, cells, 0, "Frame");
    const long long sf = IntegerCell(lines, cells, 1, "Sub Frame");
    if (!b.frame.empty() && (f < b.frame.back() || (f == b.frame.back() && sf <= b.sub_frame.back()))) {
      throw InputError(lines.Where(0) + ": frame " + std::to_string(f) + " sub frame " +
                       std::to_string(sf) + " after frame " + std::to_string(b.frame.back()) +
                       " sub frame " + std::to_string(b.sub_frame.back()) + ", expected increasing");
    }
    b.frame.push_back(f);
    b.sub_frame.push_back(sf);
    for (size_t c = 2; c < width; ++c) {
      double v = 0.0;
      if (!ParseCsvNumber(Cell(cells, c), &v)) {
        throw InputError(lines.Where(c) + ": " + b.group[c - 2] + " " + b.component[c - 2] + ": '" +
                         std::string(cells[c]) + "' is not a number");
      }
      b.values[c - 2].push_back(v * factor[c - 2]);
    }
  }
  if (b.frame.empty()) {
    throw InputError(name + ":" + std::to_string(lines.line()) + ": " + block +
                     ": no frames after the units row");
  }
  return b;
}

NexusModelOutputs ModelOutputsBlock(Lines& lines, const std::string& name) {
  const RawBlock b = ReadRawBlock(lines, name, "Model Outputs");
  NexusModelOutputs out;
  out.rate_hz = b.rate_hz;
  for (size_t r = 0; r < b.frame.size(); ++r) {
    if (b.sub_frame[r] != 0) {
      throw InputError(name + ": Model Outputs: frame " + std::to_string(b.frame[r]) + " sub frame " +
                       std::to_string(b.sub_frame[r]) + ", expected one row per frame (sub frame 0)");
    }
    out.time_s.push_back(static_cast<double>(b.frame[r] - 1) / b.rate_hz);
  }
  for (size_t c = 0; c < b.group.size(); ++c) {
    if (c == 0 || b.group[c] != b.group[c - 1]) {
      const std::string stripped = StripSubject(b.group[c]);
      if (out.Find(stripped)) {
        throw InputError(name + ":" + std::to_string(b.name_line) + ": Model Outputs: '" + stripped +
                         "' appears twice");
      }
      out.outputs.push_back(NexusModelOutput{stripped, {}, {}, {}});
    }
    NexusModelOutput& o = out.outputs.back();
    o.components.push_back(b.component[c]);
    o.units_si.push_back(b.unit_si[c]);
    o.values.push_back(b.values[c]);
  }
  return out;
}

NexusDevices DevicesBlock(Lines& lines, const std::string& name) {
  const RawBlock b = ReadRawBlock(lines, name, "Devices");
  NexusDevices out;
  out.rate_hz = b.rate_hz;
  long long max_sub = 0;
  for (const long long sf : b.sub_frame) max_sub = std::max(max_sub, sf);
  out.sub_frames = static_cast<size_t>(max_sub) + 1;
  for (size_t r = 0; r < b.frame.size(); ++r) {
    const long long k = (b.frame[r] - 1) * static_cast<long long>(out.sub_frames) + b.sub_frame[r];
    out.time_s.push_back(static_cast<double>(k) / b.rate_hz);
  }
  struct Quantity {
    const char* suffix;
    const char* components[3];
    const char* unit_si;
    std::vector<Vec3> NexusForcePlate::*field;
  };
  static const Quantity kQuantities[] = {
      {" - Force", {"Fx", "Fy", "Fz"}, "N", &NexusForcePlate::force_n},
      {" - Moment", {"Mx", "My", "Mz"}, "N·m", &NexusForcePlate::moment_nm},
      {" - CoP", {"Cx", "Cy", "Cz"}, "m", &NexusForcePlate::cop_m}};
  for (size_t c = 0; c < b.group.size();) {
    const std::string& g = b.group[c];
    size_t end = c;
    while (end < b.group.size() && b.group[end] == g) ++end;
    const Quantity* q = nullptr;
    for (const Quantity& k : kQuantities) {
      const std::string suffix = k.suffix;
      if (g.size() > suffix.size() && g.compare(g.size() - suffix.size(), suffix.size(), suffix) == 0) q = &k;
    }
    if (q == nullptr) {
      for (size_t k = c; k < end; ++k) {
        out.channels.push_back(NexusChannel{g, b.component[k], b.unit_si[k], b.values[k]});
      }
      c = end;
      continue;
    }
    const std::string plate = g.substr(0, g.size() - std::string(q->suffix).size());
    for (size_t k = 0; k < 3; ++k) {
      if (end - c != 3 || b.component[c + k] != q->components[k] || b.unit_si[c + k] != q->unit_si) {
        throw InputError(name + ":" + std::to_string(b.name_line) + ": Devices '" + g + "': columns " +
                         (end - c == 3 ? b.component[c + k] + " in " + b.unit_si[c + k] + " at " + std::to_string(k + 1)
                                       : std::to_string(end - c) + " columns") +
                         ", expected " + q->components[0] + "," + q->components[1] + "," +
                         q->components[2] + " in " + q->unit_si);
      }
    }
    NexusForcePlate* fp = nullptr;
    for (auto& existing : out.plates) {
      if (existing.name == plate) fp = &existing;
    }
    if (fp == nullptr) {
      out.plates.push_back(NexusForcePlate{plate, {}, {}, {}});
      fp = &out.plates.back();
    }
    std::vector<Vec3>& v = fp->*(q->field);
    if (!v.empty()) {
      throw InputError(name + ":" + std::to_string(b.name_line) + ": Devices '" + g + "' appears twice");
    }
    for (size_t r = 0; r < b.frame.size(); ++r) {
      v.push_back(Vec3{b.values[c][r], b.values[c + 1][r], b.values[c + 2][r]});
    }
    c = end;
  }
  return out;
}

// A block's name line: the name alone in the first cell.
std::string BlockName(std::string_view line) {
  std::vector<std::string_view> cells;
  SplitCsvLine(line, ',', &cells);
  for (size_t c = 1; c < cells.size(); ++c) {
    if (!Trim(cells[c]).empty()) return {};
  }
  return cells.empty() ? std::string() : std::string(Trim(cells[0]));
}

}  // namespace

const NexusModelOutput* NexusModelOutputs::Find(const std::string& name) const {
  for (const auto& o : outputs) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

NexusExport ParseNexusCsv(std::string_view content, const std::string& name,
                          const std::map<std::string, std::string>& marker_map) {
  Lines lines(content, name);
  NexusExport out;
  std::string_view line;
  while (lines.Next(&line)) {
    const std::string block = BlockName(line);
    const size_t at = lines.line();
    const auto twice = [&](bool present) {
      if (present) throw InputError(name + ":" + std::to_string(at) + ": a second '" + block + "' block");
    };
    if (block == "Trajectories") {
      twice(out.trajectories.has_value());
      out.trajectories = TrajectoriesBlock(lines, name, marker_map);
    } else if (block == "Model Outputs") {
      twice(out.model_outputs.has_value());
      out.model_outputs = ModelOutputsBlock(lines, name);
    } else if (block == "Devices") {
      twice(out.devices.has_value());
      out.devices = DevicesBlock(lines, name);
    }
  }
  if (!out.trajectories && !out.model_outputs && !out.devices) {
    throw InputError(name + ": no 'Trajectories', 'Model Outputs' or 'Devices' line (expected a "
                            "Vicon Nexus CSV export)");
  }
  if (out.trajectories && out.devices) {
    const double camera_hz = out.devices->rate_hz / static_cast<double>(out.devices->sub_frames);
    if (std::fabs(camera_hz - out.trajectories->rate_hz) > 1e-9 * out.trajectories->rate_hz) {
      throw InputError(name + ": Devices at " + CompactNumber(out.devices->rate_hz) + " Hz with " +
                       std::to_string(out.devices->sub_frames) + " sub frames per frame imply " +
                       CompactNumber(camera_hz) + " frames/s, but Trajectories are at " +
                       CompactNumber(out.trajectories->rate_hz) + " Hz");
    }
  }
  return out;
}

NexusExport ReadNexusCsv(const std::filesystem::path& path,
                         const std::map<std::string, std::string>& marker_map) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": missing file");
  return ParseNexusCsv(ReadFile(path), path.string(), marker_map);
}

NexusTrajectories ParseNexusTrajectories(std::string_view content, const std::string& name,
                                         const std::map<std::string, std::string>& marker_map) {
  Lines lines(content, name);
  std::string_view line;
  while (lines.Next(&line)) {
    std::vector<std::string_view> cells;
    SplitCsvLine(line, ',', &cells);
    if (!cells.empty() && Trim(cells[0]) == "Trajectories") return TrajectoriesBlock(lines, name, marker_map);
  }
  throw InputError(name + ": no 'Trajectories' line (expected a Vicon Nexus trajectory "
                          "CSV export)");
}

bool IsNexusExport(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string first;
  if (!in || !std::getline(in, first)) return false;
  if (first.compare(0, 3, "\xEF\xBB\xBF") == 0) first.erase(0, 3);  // UTF-8 BOM
  const std::string block = BlockName(first);
  return block == "Trajectories" || block == "Model Outputs" || block == "Devices";
}

NexusTrajectories ReadNexusTrajectories(const std::filesystem::path& path,
                                        const std::map<std::string, std::string>& marker_map) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": missing file");
  return ParseNexusTrajectories(ReadFile(path), path.string(), marker_map);
}

}  // namespace ankletune::datasets
