// What both import paths share: helpers, axis detection, metadata, events
// files, the report's summary and the dispatch (datasets/import.h).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "datasets/import.h"
#include "datasets/import_detail.h"
#include "datasets/input_error.h"

namespace ankletune::datasets {
namespace import_detail {

Vec3 ToSession(const Vec3& lab, const AxisMap& a) {
  return Vec3{a.ml.sign * Component(lab, a.ml.lab_axis), a.ap.sign * Component(lab, a.ap.lab_axis),
              a.vt.sign * Component(lab, a.vt.lab_axis)};
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return kNaN;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// Names a role may go by in common marker sets, after the map's own name.
std::vector<std::string> Candidates(const std::string& role) {
  const std::string s = role.substr(0, 1);
  if (role.substr(1) == "ASI") return {role, role + "S"};
  if (role.substr(1) == "PSI") return {role, role + "S"};
  if (role.substr(1) == "HEE") return {role, s + "HEEL"};
  if (role.substr(1) == "TOE") return {role, s + "MT2", s + "TOE"};
  return {role};
}

// Pelvis centroid of one frame (mean of the pelvis markers present).
Vec3 PelvisCentroid(const MarkerSet& m, const std::map<std::string, std::string>& roles, size_t i) {
  double x = 0, y = 0, z = 0;
  int n = 0;
  for (const char* r : {"LASI", "RASI", "LPSI", "RPSI"}) {
    const auto it = roles.find(r);
    if (it == roles.end()) continue;
    const MarkerTrajectory* t = m.Find(it->second);
    if (!t || !Valid(t->position_m[i])) continue;
    x += t->position_m[i].x;
    y += t->position_m[i].y;
    z += t->position_m[i].z;
    ++n;
  }
  if (n == 0) return Vec3{};
  return Vec3{x / n, y / n, z / n};
}

const MarkerTrajectory* RoleMarker(const MarkerSet& m, const std::map<std::string, std::string>& roles,
                                   const char* role) {
  const auto it = roles.find(role);
  return it == roles.end() ? nullptr : m.Find(it->second);
}

// Horizontal distance from p to segment a-b (b may be invalid: point a).
double DistanceToSegment(double px, double py, const Vec3& a, const Vec3& b) {
  if (!Valid(a)) return kNaN;
  if (!Valid(b)) return std::hypot(px - a.x, py - a.y);
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((px - a.x) * dx + (py - a.y) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (a.x + t * dx), py - (a.y + t * dy));
}

void MarkersToSession(const MarkerSet& lab, const AxisMap& axes, MarkerSet* out) {
  out->time_s = lab.time_s;
  for (const auto& t : lab.markers) {
    MarkerTrajectory m;
    m.name = t.name;
    m.position_m.reserve(t.position_m.size());
    for (const auto& p : t.position_m) m.position_m.push_back(Valid(p) ? ToSession(p, axes) : Vec3{});
    out->markers.push_back(std::move(m));
  }
}

void FinishMeta(Session* s, const ImportMap& map, double rate_hz) {
  s->meta.source = "imported";
  s->meta.controller.kind = ControllerKind::kNone;
  s->meta.marker_rate_hz = rate_hz;
  s->meta.cop_rate_hz = rate_hz;
  s->meta.prosthesis_rate_hz = rate_hz;
  if (map.subject_id_given) s->meta.subject.id = map.subject.id;
  if (map.mass_given) s->meta.subject.mass_kg = map.subject.mass_kg;
  if (map.leg_length_given) s->meta.subject.leg_length_m = map.subject.leg_length_m;
  if (map.side_given) s->meta.subject.prosthetic_side = map.subject.prosthetic_side;
  if (!map.notes.empty()) s->meta.notes = map.notes;
}

void SortEvents(std::vector<GaitEvent>* e) {
  std::stable_sort(e->begin(), e->end(),
                   [](const GaitEvent& a, const GaitEvent& b) { return a.time_s < b.time_s; });
}

std::vector<GaitEvent> EventsFromCsv(const std::filesystem::path& path, const ImportMap& map) {
  const CsvTable t = ReadCsv(path);
  std::vector<GaitEvent> out;
  for (int s = 0; s < 2; ++s) {
    for (int k = 0; k < 2; ++k) {
      const std::string& col = map.event_columns[s][k];
      if (col.empty()) continue;
      for (double v : t.Column(col)) {
        if (std::isnan(v)) continue;
        out.push_back(GaitEvent{v * map.time_to_s, s == 0 ? Side::kLeft : Side::kRight,
                                k == 0 ? EventKind::kFootStrike : EventKind::kToeOff});
      }
    }
  }
  if (out.empty()) {
    throw InputError(path.string() + ": no events read: name the columns in the map's [events] "
                     "(left_foot_strike, right_foot_strike, left_toe_off, right_toe_off)");
  }
  SortEvents(&out);
  return out;
}

}  // namespace import_detail

using namespace import_detail;

std::string ImportReport::Summary() const {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(3);
  o << "axes: " << axes << (axes_detected ? " (detected: " + axes_reason + ")" : " (from map)") << "\n";
  o << "markers:";
  for (const auto& [role, name] : markers) o << " " << role << "=" << name;
  o << "\n";
  if (!missing_roles.empty()) {
    o << "missing roles:";
    for (const auto& r : missing_roles) o << " " << r;
    o << "\n";
  }
  size_t assigned = 0;
  for (const auto& c : contacts) {
    if (c.foot == "left" || c.foot == "right") ++assigned;
  }
  o << "plate contacts: " << contacts.size() << " (" << assigned << " assigned, "
    << contacts_left_out << " left out)\n";
  for (const auto& c : contacts) {
    o << "  plate " << c.plate + 1 << " " << c.start_s << "-" << c.end_s << " s: " << c.foot << "\n";
  }
  o << "events: " << events << "\n";
  o << "speed: " << speed_m_per_s << " m/s (" << speed_source << ")\n";
  for (const auto& n : notes) o << "note: " << n << "\n";
  return o.str();
}

AxisMap DetectAxes(const MarkerSet& lab, const std::map<std::string, std::string>& roles,
                   SignedAxis vertical, std::string* why) {
  const size_t n = lab.size();
  int h[2];
  {
    int k = 0;
    for (int a = 0; a < 3; ++a) {
      if (a != vertical.lab_axis) h[k++] = a;
    }
  }
  double dir[2] = {0.0, 0.0};
  // Overground: the pelvis' net travel.
  size_t a = 0, b = n == 0 ? 0 : n - 1;
  while (a < n && !Valid(PelvisCentroid(lab, roles, a))) ++a;
  while (b > a && !Valid(PelvisCentroid(lab, roles, b))) --b;
  if (b > a) {
    const Vec3 pa = PelvisCentroid(lab, roles, a), pb = PelvisCentroid(lab, roles, b);
    dir[0] = Component(pb, h[0]) - Component(pa, h[0]);
    dir[1] = Component(pb, h[1]) - Component(pa, h[1]);
  }
  const double travel = std::hypot(dir[0], dir[1]);
  if (travel > kOvergroundMinTravel_m) {
    std::ostringstream o;
    o.precision(2);
    o << std::fixed << "pelvis travelled " << travel << " m";
    *why = o.str();
  } else {
    // Treadmill: the feet point where the subject walks.
    dir[0] = dir[1] = 0.0;
    size_t used = 0;
    const char* pairs[2][2] = {{"LHEE", "LTOE"}, {"RHEE", "RTOE"}};
    for (const auto& pr : pairs) {
      const MarkerTrajectory* he = RoleMarker(lab, roles, pr[0]);
      const MarkerTrajectory* to = RoleMarker(lab, roles, pr[1]);
      if (!he || !to) continue;
      for (size_t i = 0; i < n; ++i) {
        if (!Valid(he->position_m[i]) || !Valid(to->position_m[i])) continue;
        dir[0] += Component(to->position_m[i], h[0]) - Component(he->position_m[i], h[0]);
        dir[1] += Component(to->position_m[i], h[1]) - Component(he->position_m[i], h[1]);
        ++used;
      }
    }
    if (used == 0) {
      throw InputError("cannot detect the direction of progression: the pelvis travelled " +
                       std::to_string(travel) + " m (< 0.5 m) and no heel/toe marker pair is "
                       "present; give [axes] ml/ap/vt in the map");
    }
    *why = "heel-to-toe direction over " + std::to_string(used) + " foot samples (treadmill)";
  }
  AxisMap m;
  m.vt = vertical;
  const int k = std::fabs(dir[0]) >= std::fabs(dir[1]) ? 0 : 1;
  m.ap = SignedAxis{h[k], dir[k] >= 0 ? 1.0 : -1.0};
  // ml = ap × vt as signed unit vectors.
  double e_ap[3] = {0, 0, 0}, e_vt[3] = {0, 0, 0};
  e_ap[m.ap.lab_axis] = m.ap.sign;
  e_vt[m.vt.lab_axis] = m.vt.sign;
  const double c[3] = {e_ap[1] * e_vt[2] - e_ap[2] * e_vt[1], e_ap[2] * e_vt[0] - e_ap[0] * e_vt[2],
                       e_ap[0] * e_vt[1] - e_ap[1] * e_vt[0]};
  for (int i = 0; i < 3; ++i) {
    if (c[i] != 0.0) m.ml = SignedAxis{i, c[i]};
  }
  return m;
}

Session ImportRecording(const std::filesystem::path& path, const ImportMap& map,
                        ImportReport* report, const ImportOptions& options) {
  RecordingFormat f = map.format;
  if (f == RecordingFormat::kAuto) {
    const std::string ext = Lower(path.extension().string());
    if (ext == ".c3d") f = RecordingFormat::kC3d;
    else if (ext == ".csv" || ext == ".txt") f = RecordingFormat::kCsv;
    else {
      throw InputError(path.string() + ": cannot tell the format from the extension '" + ext +
                       "': set format = \"c3d\" or \"csv\" in the map");
    }
  }
  if (f == RecordingFormat::kC3d) return ImportC3d(c3d::ReadC3d(path), map, report);
  return ImportCsvTable(ReadCsv(path), map, path.parent_path(), report, options);
}


}  // namespace ankletune::datasets
