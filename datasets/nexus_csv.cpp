#include "datasets/nexus_csv.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "datasets/atomic_file.h"
#include "datasets/csv_table.h"
#include "datasets/input_error.h"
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

}  // namespace

NexusTrajectories ParseNexusTrajectories(std::string_view content, const std::string& name,
                                         const std::map<std::string, std::string>& marker_map) {
  Lines lines(content, name);
  std::string_view line;
  bool found = false;
  while (lines.Next(&line)) {
    std::vector<std::string_view> cells;
    SplitCsvLine(line, ',', &cells);
    if (!cells.empty() && Trim(cells[0]) == "Trajectories") {
      found = true;
      break;
    }
  }
  if (!found) {
    throw InputError(name + ": no 'Trajectories' line (expected a Vicon Nexus trajectory "
                            "CSV export)");
  }

  NexusTrajectories out;
  {
    const auto cells = lines.Row("the frame rate");
    double rate = 0.0;
    if (!ParseCsvNumber(Cell(cells, 0), &rate) || !(rate > 0.0) || !std::isfinite(rate)) {
      throw InputError(lines.Where(0) + ": frame rate '" + std::string(Cell(cells, 0)) +
                       "', expected a positive number in Hz");
    }
    out.rate_hz = rate;
  }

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
    std::string stripped(name_cells[c]);
    const size_t colon = stripped.rfind(':');
    if (colon != std::string::npos) stripped = stripped.substr(colon + 1);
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

NexusTrajectories ReadNexusTrajectories(const std::filesystem::path& path,
                                        const std::map<std::string, std::string>& marker_map) {
  if (!std::filesystem::exists(path)) throw InputError(path.string() + ": missing file");
  return ParseNexusTrajectories(ReadFile(path), path.string(), marker_map);
}

}  // namespace ankletune::datasets
