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

RoleMap FindRoles(const ImportMap& map, const std::function<bool(const std::string&)>& has,
                  const std::string& file, const std::string& where, ImportReport* report) {
  RoleMap roles;
  for (const char* role : kMarkerRoles) {
    const auto it = map.marker_names.find(role);
    if (it != map.marker_names.end()) {
      if (!has(it->second)) {
        throw InputError(file + ": marker '" + it->second + "' (map " + map.path + ", markers." +
                         role + ") is not in " + where);
      }
      roles[role] = it->second;
      continue;
    }
    for (const auto& nm : Candidates(role)) {
      if (has(nm)) {
        roles[role] = nm;
        break;
      }
    }
    if (!roles.count(role)) report->missing_roles.push_back(role);
  }
  report->markers = roles;
  if (roles.empty()) {
    throw InputError(file + ": none of the marker roles LASI RASI LPSI RPSI LHEE RHEE LTOE "
                     "RTOE was found; name them in the map's [markers]");
  }
  return roles;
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

AxisMap SessionMarkers(const MarkerSet& lab, const RoleMap& roles, const ImportMap& map,
                       SignedAxis vertical, Session* s, ImportReport* report) {
  AxisMap axes;
  if (map.axes) {
    axes = *map.axes;
  } else {
    axes = DetectAxes(lab, roles, vertical, &report->axes_reason);
    report->axes_detected = true;
  }
  report->axes = axes.ToString();
  MarkersToSession(lab, axes, &s->markers);
  s->meta.marker_map = roles;
  return axes;
}

namespace {

void Assume(Session* s, ImportReport* report, const std::string& key, const std::string& value,
            const std::string& how_to_give) {
  s->meta.assumed.push_back(key);
  report->assumed.push_back(key + " = " + value + " (session default; " + how_to_give + ")");
}

std::string Short(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

void FinishMeta(Session* s, const ImportMap& map, double rate_hz, const ImportOptions& options,
                const FromRecording& recorded, ImportReport* report) {
  s->meta.source = "imported";
  s->meta.controller.kind = ControllerKind::kNone;
  s->meta.marker_rate_hz = rate_hz;
  s->meta.cop_rate_hz = rate_hz;
  s->meta.prosthesis_rate_hz = rate_hz;
  if (map.mos_ap) s->meta.mos_ap = *map.mos_ap;
  SubjectInfo& subj = s->meta.subject;
  if (map.subject_id_given) subj.id = map.subject.id;
  if (map.mass_given) subj.mass_kg = map.subject.mass_kg;
  if (options.mass_kg) subj.mass_kg = *options.mass_kg;
  if (!map.mass_given && !options.mass_kg && !recorded.mass) {
    Assume(s, report, "subject.mass_kg", Short(subj.mass_kg) + " kg",
           "the recording carries no body mass: give [subject] mass_kg in the map or --mass-kg");
  }
  if (map.leg_length_given) subj.leg_length_m = map.subject.leg_length_m;
  if (options.leg_length_m) subj.leg_length_m = *options.leg_length_m;
  if (!map.leg_length_given && !options.leg_length_m && !recorded.leg_length) {
    Assume(s, report, "subject.leg_length_m", Short(subj.leg_length_m) + " m",
           "give [subject] leg_length_m in the map or --leg-length-m");
  }
  if (map.side_given) subj.prosthetic_side = map.subject.prosthetic_side;
  if (options.ankle_side) subj.prosthetic_side = *options.ankle_side;
  if (!map.side_given && !options.ankle_side) {
    Assume(s, report, "subject.prosthetic_side", ToString(subj.prosthetic_side),
           "give [subject] prosthetic_side in the map or --ankle-side");
  }
  if (!map.notes.empty()) s->meta.notes = map.notes;
}

bool IsTreadmill(const MarkerSet& m, const RoleMap& roles) {
  const size_t n = m.size();
  size_t a = 0, b = n == 0 ? 0 : n - 1;
  while (a < n && !Valid(PelvisCentroid(m, roles, a))) ++a;
  while (b > a && !Valid(PelvisCentroid(m, roles, b))) --b;
  if (b <= a) return false;
  const Vec3 d = PelvisCentroid(m, roles, b), c = PelvisCentroid(m, roles, a);
  return std::hypot(d.x - c.x, d.y - c.y) <= kOvergroundMinTravel_m;
}

namespace {

// Walking speed from markers (step 6 of import.h), session axes.
double MarkerSpeed(const Session& s, const RoleMap& roles, bool treadmill, std::string* source) {
  const MarkerSet& m = s.markers;
  const size_t n = m.size();
  if (n < 2) return kNaN;
  if (!treadmill) {
    size_t a = 0, b = n - 1;
    while (a < n && !Valid(PelvisCentroid(m, roles, a))) ++a;
    while (b > a && !Valid(PelvisCentroid(m, roles, b))) --b;
    if (b <= a) return kNaN;
    *source = "pelvis centroid mean AP speed";
    return std::fabs(PelvisCentroid(m, roles, b).y - PelvisCentroid(m, roles, a).y) /
           (m.time_s[b] - m.time_s[a]);
  }
  // Treadmill: the loaded foot moves with the belt.
  std::vector<double> v;
  const MarkerTrajectory* heel[2] = {RoleMarker(m, roles, "LHEE"), RoleMarker(m, roles, "RHEE")};
  const FootCop* cop[2] = {&s.cop.left, &s.cop.right};
  for (int f = 0; f < 2; ++f) {
    if (!heel[f] || cop[f]->force_vt_n.size() != n) continue;
    for (size_t i = 1; i + 1 < n; ++i) {
      if (!(cop[f]->force_vt_n[i] > 0.0) || std::isnan(cop[f]->cop_ml_m[i])) continue;
      const Vec3& p0 = heel[f]->position_m[i - 1];
      const Vec3& p1 = heel[f]->position_m[i + 1];
      if (!Valid(p0) || !Valid(p1)) continue;
      v.push_back(-(p1.y - p0.y) / (m.time_s[i + 1] - m.time_s[i - 1]));
    }
  }
  *source = "median AP speed of the loaded heel (belt speed)";
  return Median(v);
}

}  // namespace

void FinishSpeed(Session* s, const ImportMap& map, const ImportOptions& options, double belt_speed,
                 const RoleMap& roles, bool treadmill, ImportReport* report) {
  if (options.speed_m_per_s) {
    s->meta.speed_m_per_s = *options.speed_m_per_s;
    report->speed_source = "--speed";
  } else if (map.speed_m_per_s) {
    s->meta.speed_m_per_s = *map.speed_m_per_s;
    report->speed_source = "map";
  } else if (std::isfinite(belt_speed)) {
    s->meta.speed_m_per_s = belt_speed;
    report->speed_source = "median of the belt-speed columns";
  } else {
    const double v = MarkerSpeed(*s, roles, treadmill, &report->speed_source);
    if (std::isfinite(v) && v > 0.0) {
      s->meta.speed_m_per_s = v;
    } else {
      report->speed_source = "assumed";
      Assume(s, report, "speed_m_per_s", Short(s->meta.speed_m_per_s) + " m/s",
             "no belt-speed column and no usable pelvis/heel markers: give speed_m_per_s in the "
             "map or --speed");
    }
  }
  report->speed_m_per_s = s->meta.speed_m_per_s;
}

const CsvAnkleColumns* AnkleChannels(const Session& s, const ImportMap& map, const ImportOptions& options,
                                     Side* side, ImportReport* report) {
  *side = options.ankle_side ? *options.ankle_side : s.meta.subject.prosthetic_side;
  const int si = *side == Side::kLeft ? 0 : 1;
  if (map.ankle[si]) return &*map.ankle[si];
  if (map.ankle[0] || map.ankle[1]) {
    report->notes.push_back(std::string("no ankle channels for the ") + ToString(*side) + " side");
  }
  return nullptr;
}

void FillAnkle(Session* s, Side side, const std::vector<double>& time_s,
               const std::vector<double>& angle_raw, const std::vector<double>& moment_raw,
               const CsvAnkleColumns& a, const std::string& angle_name, const std::string& moment_name,
               ImportReport* report) {
  const size_t n = time_s.size();
  s->prosthesis.time_s = time_s;
  s->prosthesis.ankle_angle_rad.resize(n);
  s->prosthesis.ankle_moment_nm.resize(n);
  for (size_t i = 0; i < n; ++i) {
    s->prosthesis.ankle_angle_rad[i] = a.angle.ToSi(angle_raw[i]);
    s->prosthesis.ankle_moment_nm[i] = a.moment.ToSi(moment_raw[i]);
  }
  s->prosthesis.motor_position_m.assign(n, kNaN);
  s->prosthesis.tibia_gyro_rad_per_s.assign(n, kNaN);
  s->meta.subject.prosthetic_side = side;
  report->notes.push_back(std::string("prosthesis.csv holds the ") + ToString(side) + " ankle (angle " +
                          angle_name + ", moment " + moment_name + "); motor position and gyro are absent");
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
    if (c.foot == "left" || c.foot == "right" || c.foot == "split") ++assigned;
  }
  o << "plate contacts: " << contacts.size() << " (" << assigned << " assigned, "
    << contacts_left_out << " left out)\n";
  for (const auto& c : contacts) {
    o << "  plate " << c.plate + 1 << " " << c.start_s << "-" << c.end_s << " s: " << c.foot;
    if (c.foot == "split") {
      o << " (left " << c.frames_left << ", right " << c.frames_right << ", dropped "
        << c.frames_dropped << " frames)";
    }
    o << "\n";
  }
  o << "events: " << events << "\n";
  o << "speed: " << speed_m_per_s << " m/s (" << speed_source << ")\n";
  for (const auto& a : assumed) o << "assumed: " << a << "\n";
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
    else if (ext == ".csv" || ext == ".txt") f = IsNexusExport(path) ? RecordingFormat::kNexus : RecordingFormat::kCsv;
    else {
      throw InputError(path.string() + ": cannot tell the format from the extension '" + ext +
                       "': set format = \"c3d\", \"csv\" or \"nexus\" in the map");
    }
  }
  if (f == RecordingFormat::kC3d) return ImportC3d(c3d::ReadC3d(path), map, report, options);
  if (f == RecordingFormat::kNexus) return ImportNexus(ReadNexusCsv(path), path.string(), map, report, options);
  return ImportCsvTable(ReadCsv(path), map, path.parent_path(), report, options);
}


}  // namespace ankletune::datasets
