#include "datasets/import.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "datasets/force_plate.h"
#include "datasets/input_error.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

constexpr double kOvergroundMinTravel_m = 0.5;   // pelvis net travel: overground
constexpr double kMaxCopToFoot_m = 0.15;         // CoP farther from both feet: unexplained
constexpr size_t kMinContactFrames = 3;          // shorter runs are noise
constexpr size_t kSwingMarginFrames = 5;         // overground: known-unloaded margin

double Component(const Vec3& v, int axis) { return axis == 0 ? v.x : axis == 1 ? v.y : v.z; }

Vec3 ToSession(const Vec3& lab, const AxisMap& a) {
  return Vec3{a.ml.sign * Component(lab, a.ml.lab_axis), a.ap.sign * Component(lab, a.ap.lab_axis),
              a.vt.sign * Component(lab, a.vt.lab_axis)};
}

bool Valid(const Vec3& v) { return !std::isnan(v.x) && !std::isnan(v.y) && !std::isnan(v.z); }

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

struct Contact {
  size_t plate, begin, end;  // [begin, end)
  int foot = -1;             // 0 left, 1 right, -1 none, 2 both
};

// Fills the session's CoP track from per-plate tracks already in session
// coordinates: cop (ML, AP, VT) and vertical force.
void BuildCop(const std::vector<std::vector<Vec3>>& cop, const std::vector<std::vector<double>>& fz,
              const std::vector<PlateFoot>& fixed, const MarkerSet& m,
              const std::map<std::string, std::string>& roles, bool treadmill,
              const std::vector<double>& time, Session* s, ImportReport* report) {
  const size_t n = time.size();
  const MarkerTrajectory* heel[2] = {RoleMarker(m, roles, "LHEE"), RoleMarker(m, roles, "RHEE")};
  const MarkerTrajectory* toe[2] = {RoleMarker(m, roles, "LTOE"), RoleMarker(m, roles, "RTOE")};
  std::vector<Contact> contacts;
  for (size_t p = 0; p < cop.size(); ++p) {
    size_t i = 0;
    while (i < n) {
      if (std::isnan(cop[p][i].x)) {
        ++i;
        continue;
      }
      size_t j = i;
      while (j < n && !std::isnan(cop[p][j].x)) ++j;
      if (j - i >= kMinContactFrames) contacts.push_back(Contact{p, i, j});
      i = j;
    }
  }
  FootCop* feet[2] = {&s->cop.left, &s->cop.right};
  for (FootCop* f : feet) {
    f->cop_ml_m.assign(n, kNaN);
    f->cop_ap_m.assign(n, kNaN);
    f->force_vt_n.assign(n, treadmill ? 0.0 : kNaN);
  }
  std::vector<double> sum_f[2] = {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  std::vector<double> sum_x[2] = {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  std::vector<double> sum_y[2] = {std::vector<double>(n, 0.0), std::vector<double>(n, 0.0)};
  std::vector<char> unknown(n, 0);
  for (auto& c : contacts) {
    const PlateFoot pf = c.plate < fixed.size() ? fixed[c.plate] : PlateFoot::kAuto;
    size_t nearest[2] = {0, 0}, unexplained = 0;
    if (pf == PlateFoot::kLeft) c.foot = 0;
    else if (pf == PlateFoot::kRight) c.foot = 1;
    else if (pf == PlateFoot::kNone) c.foot = -1;
    else {
      for (size_t i = c.begin; i < c.end; ++i) {
        double d[2] = {kNaN, kNaN};
        for (int f = 0; f < 2; ++f) {
          if (heel[f]) {
            d[f] = DistanceToSegment(cop[c.plate][i].x, cop[c.plate][i].y, heel[f]->position_m[i],
                                     toe[f] ? toe[f]->position_m[i] : Vec3{});
          }
        }
        int best = -1;
        if (!std::isnan(d[0]) && (std::isnan(d[1]) || d[0] <= d[1])) best = 0;
        else if (!std::isnan(d[1])) best = 1;
        if (best < 0 || d[best] > kMaxCopToFoot_m) {
          ++unexplained;
          continue;
        }
        ++nearest[best];
      }
      // Both feet: each nearest for a share of the contact that a heel
      // strike's brief CoP transient next to the other foot cannot reach.
      const size_t need = std::max(kBothFeetMinFrames, (c.end - c.begin) / 10);
      if (nearest[0] >= need && nearest[1] >= need) c.foot = 2;
      else if (nearest[0] + nearest[1] == 0 || 2 * unexplained > c.end - c.begin) c.foot = -1;
      else c.foot = nearest[0] >= nearest[1] ? 0 : 1;
    }
    PlateContact pc;
    pc.plate = c.plate;
    pc.start_s = time[c.begin];
    pc.end_s = time[c.end - 1];
    pc.frames = c.end - c.begin;
    for (size_t i = c.begin; i < c.end; ++i) pc.peak_force_n = std::max(pc.peak_force_n, fz[c.plate][i]);
    pc.foot = c.foot == 0 ? "left" : c.foot == 1 ? "right" : c.foot == 2 ? "both (left out)" : "none";
    if (c.foot == 2 || c.foot == -1) {
      ++report->contacts_left_out;
      std::ostringstream msg;
      msg.setf(std::ios::fixed);
      msg.precision(2);
      msg << "plate " << c.plate + 1 << " contact " << pc.start_s << "-" << pc.end_s << " s: "
          << (c.foot == 2 ? "touched by both feet (left " + std::to_string(nearest[0]) +
                                " frames, right " + std::to_string(nearest[1]) + ")"
                          : std::string("no foot near the CoP"))
          << ", left out";
      report->notes.push_back(msg.str());
      if (c.foot == 2) {
        for (size_t i = c.begin; i < c.end; ++i) unknown[i] = 1;
      }
    } else {
      for (size_t i = c.begin; i < c.end; ++i) {
        const double f = fz[c.plate][i];
        sum_f[c.foot][i] += f;
        sum_x[c.foot][i] += f * cop[c.plate][i].x;
        sum_y[c.foot][i] += f * cop[c.plate][i].y;
      }
    }
    report->contacts.push_back(pc);
  }
  for (int f = 0; f < 2; ++f) {
    for (size_t i = 0; i < n; ++i) {
      if (sum_f[f][i] > 0.0) {
        feet[f]->force_vt_n[i] = sum_f[f][i];
        feet[f]->cop_ml_m[i] = sum_x[f][i] / sum_f[f][i];
        feet[f]->cop_ap_m[i] = sum_y[f][i] / sum_f[f][i];
      }
    }
    if (!treadmill) {
      // Overground, a foot off every plate is in swing just before and after
      // a plate contact; elsewhere its load is unknown (NaN).
      for (const auto& c : contacts) {
        if (c.foot != f) continue;
        for (size_t k = 1; k <= kSwingMarginFrames; ++k) {
          if (c.begin >= k && std::isnan(feet[f]->force_vt_n[c.begin - k])) feet[f]->force_vt_n[c.begin - k] = 0.0;
          if (c.end - 1 + k < n && std::isnan(feet[f]->force_vt_n[c.end - 1 + k])) feet[f]->force_vt_n[c.end - 1 + k] = 0.0;
        }
      }
    }
  }
  for (size_t i = 0; i < n; ++i) {
    if (!unknown[i]) continue;
    for (FootCop* f : feet) {
      f->force_vt_n[i] = kNaN;
      f->cop_ml_m[i] = f->cop_ap_m[i] = kNaN;
    }
  }
}

// Walking speed from markers (step 6 of the header).
double MarkerSpeed(const Session& s, const std::map<std::string, std::string>& roles, bool treadmill,
                   std::string* source) {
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

}  // namespace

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

Session ImportC3d(const c3d::File& file, const ImportMap& map, ImportReport* report_out) {
  ImportReport local;
  ImportReport* report = report_out ? report_out : &local;
  *report = ImportReport{};
  Session s;
  const size_t n = file.frame_count;
  if (n < 2) throw InputError(file.path + ": " + std::to_string(n) + " frames, expected at least 2");

  // 1. markers for the roles, in lab coordinates first.
  MarkerSet lab;
  lab.time_s.resize(n);
  for (size_t i = 0; i < n; ++i) lab.time_s[i] = file.FrameTime(i);
  std::map<std::string, std::string> roles;
  for (const char* role : kMarkerRoles) {
    std::vector<std::string> names;
    const auto it = map.marker_names.find(role);
    if (it != map.marker_names.end()) names.push_back(it->second);
    else names = Candidates(role);
    int idx = -1;
    for (const auto& nm : names) {
      idx = file.PointIndex(nm);
      if (idx >= 0) {
        roles[role] = nm;
        break;
      }
    }
    if (idx < 0) {
      if (it != map.marker_names.end()) {
        throw InputError(file.path + ": marker '" + it->second + "' (map " + map.path +
                         ", markers." + role + ") is not in POINT:LABELS");
      }
      report->missing_roles.push_back(role);
      continue;
    }
    if (lab.Find(roles[role])) continue;  // one label serving two roles
    MarkerTrajectory t;
    t.name = roles[role];
    t.position_m.resize(n);
    for (size_t i = 0; i < n; ++i) t.position_m[i] = file.Point(i, static_cast<size_t>(idx));
    lab.markers.push_back(std::move(t));
  }
  report->markers = roles;
  if (lab.markers.empty()) {
    throw InputError(file.path + ": none of the marker roles LASI RASI LPSI RPSI LHEE RHEE LTOE "
                     "RTOE was found; name them in the map's [markers]");
  }

  // 2. axes.
  SignedAxis vertical{2, 1.0};
  if (const c3d::Parameter* ys = file.Find("POINT", "Y_SCREEN"); ys && !ys->strings.empty()) {
    vertical = ParseSignedAxis(ys->strings[0], file.path + ": parameter POINT:Y_SCREEN");
  }
  AxisMap axes;
  if (map.axes) {
    axes = *map.axes;
  } else {
    axes = DetectAxes(lab, roles, vertical, &report->axes_reason);
    report->axes_detected = true;
  }
  report->axes = axes.ToString();
  bool treadmill = false;
  {
    size_t a = 0, b = n - 1;
    while (a < n && !Valid(PelvisCentroid(lab, roles, a))) ++a;
    while (b > a && !Valid(PelvisCentroid(lab, roles, b))) --b;
    if (b > a) {
      const Vec3 d = ToSession(PelvisCentroid(lab, roles, b), axes);
      const Vec3 c = ToSession(PelvisCentroid(lab, roles, a), axes);
      treadmill = std::hypot(d.x - c.x, d.y - c.y) <= kOvergroundMinTravel_m;
    }
  }
  s.markers.time_s = lab.time_s;
  for (const auto& t : lab.markers) {
    MarkerTrajectory out;
    out.name = t.name;
    out.position_m.reserve(n);
    for (const auto& p : t.position_m) out.position_m.push_back(Valid(p) ? ToSession(p, axes) : Vec3{});
    s.markers.markers.push_back(std::move(out));
  }
  s.meta.marker_map = roles;

  // 3-4. plates -> CoP per foot.
  s.cop.time_s = lab.time_s;
  ForcePlateOptions po;
  po.min_vertical_force_n = map.min_vertical_force_n;
  po.lab_up_axis = axes.vt.lab_axis;
  po.lab_up_sign = axes.vt.sign;
  const auto plates = ComputeForcePlates(file, po);
  std::vector<std::vector<Vec3>> cop(plates.size());
  std::vector<std::vector<double>> fz(plates.size());
  for (size_t p = 0; p < plates.size(); ++p) {
    if (plates[p].sign_flipped) {
      report->notes.push_back("plate " + std::to_string(p + 1) +
                              ": channels carry the force on the plate; negated to the reaction");
    }
    fz[p] = plates[p].vertical_force_n;
    cop[p].reserve(n);
    for (const auto& c : plates[p].cop_m) cop[p].push_back(Valid(c) ? ToSession(c, axes) : Vec3{});
  }
  if (plates.empty()) {
    report->notes.push_back("no FORCE_PLATFORM: cop.csv has no force data");
    s.cop.time_s.clear();
  } else {
    BuildCop(cop, fz, map.plate_feet, s.markers, roles, treadmill, s.cop.time_s, &s, report);
  }

  // 5. events.
  if (map.events == EventSource::kRecorded) {
    size_t ignored = 0;
    for (const auto& e : file.events) {
      const std::string label = Lower(e.label), ctx = Lower(e.context);
      GaitEvent g;
      g.time_s = e.time_s;
      if (ctx == "left") g.side = Side::kLeft;
      else if (ctx == "right") g.side = Side::kRight;
      else {
        ++ignored;
        continue;
      }
      if (label.find("strike") != std::string::npos || label.find("contact") != std::string::npos) {
        g.kind = EventKind::kFootStrike;
      } else if (label.find("off") != std::string::npos) {
        g.kind = EventKind::kToeOff;
      } else {
        ++ignored;
        continue;
      }
      s.recorded_events.push_back(g);
    }
    if (ignored > 0) {
      report->notes.push_back(std::to_string(ignored) + " C3D events other than Left/Right "
                              "Foot Strike/Foot Off were not kept");
    }
    if (file.events.empty()) report->notes.push_back("the C3D file has no EVENT group events");
    SortEvents(&s.recorded_events);
  } else if (map.events == EventSource::kCsv) {
    const auto dir = std::filesystem::path(file.path).parent_path();
    s.recorded_events = EventsFromCsv(dir / map.events_file, map);
  } else if (map.events == EventSource::kDetect) {
    report->notes.push_back("events: none recorded; detected at analysis (gait/events.h)");
  }
  report->events = s.recorded_events.size();

  // Subject from the file's PROCESSING group, then the map.
  if (const c3d::Parameter* bm = file.Find("PROCESSING", "BODYMASS"); bm && !bm->numbers.empty() &&
                                                                     bm->numbers[0] > 10.0) {
    s.meta.subject.mass_kg = bm->numbers[0];
  }
  {
    const c3d::Parameter* ll = file.Find("PROCESSING", "LLEGLENGTH");
    const c3d::Parameter* rl = file.Find("PROCESSING", "RLEGLENGTH");
    if (ll && rl && !ll->numbers.empty() && !rl->numbers.empty() && ll->numbers[0] > 300.0 &&
        rl->numbers[0] > 300.0) {
      s.meta.subject.leg_length_m = units::MmToM(0.5 * (ll->numbers[0] + rl->numbers[0]));
    }
  }
  if (const c3d::Parameter* sn = file.Find("SUBJECTS", "NAMES"); sn && !sn->strings.empty() &&
                                                                !sn->strings[0].empty()) {
    s.meta.subject.id = sn->strings[0];
  }
  FinishMeta(&s, map, file.point_rate_hz);
  if (s.meta.notes.empty()) s.meta.notes = "imported from " + std::filesystem::path(file.path).filename().string();

  // 6. speed.
  if (map.speed_m_per_s) {
    s.meta.speed_m_per_s = *map.speed_m_per_s;
    report->speed_source = "map";
  } else {
    const double v = MarkerSpeed(s, roles, treadmill, &report->speed_source);
    if (std::isfinite(v) && v > 0.0) s.meta.speed_m_per_s = v;
    else report->speed_source = "unknown (default kept)";
  }
  report->speed_m_per_s = s.meta.speed_m_per_s;
  return s;
}

Session ImportCsvTable(const CsvTable& t, const ImportMap& map, const std::filesystem::path& data_dir,
                       ImportReport* report_out, const ImportOptions& options) {
  ImportReport local;
  ImportReport* report = report_out ? report_out : &local;
  *report = ImportReport{};
  Session s;
  const size_t n = t.rows();
  if (n < 2) throw InputError(t.path + ": " + std::to_string(n) + " rows, expected at least 2");
  std::vector<double> time = t.Column(map.time_column);
  for (size_t i = 0; i < n; ++i) {
    time[i] *= map.time_to_s;
    if (std::isnan(time[i]) || (i > 0 && !(time[i] > time[i - 1]))) {
      throw InputError(t.Where(i) + ": column '" + map.time_column +
                       "': time must be present and increasing");
    }
  }
  std::vector<double> dt(n - 1);
  for (size_t i = 0; i + 1 < n; ++i) dt[i] = time[i + 1] - time[i];
  const double rate = 1.0 / Median(dt);

  // Markers in lab coordinates.
  MarkerSet lab;
  lab.time_s = time;
  std::map<std::string, std::string> roles;
  for (const auto& [role, c] : map.csv_markers) {
    roles[role] = c.name;
    if (lab.Find(c.name)) continue;
    MarkerTrajectory tr;
    tr.name = c.name;
    const auto& x = t.Column(c.lab_xyz[0]);
    const auto& y = t.Column(c.lab_xyz[1]);
    const auto& z = t.Column(c.lab_xyz[2]);
    tr.position_m.resize(n);
    for (size_t i = 0; i < n; ++i) tr.position_m[i] = Vec3{x[i] * c.to_m, y[i] * c.to_m, z[i] * c.to_m};
    lab.markers.push_back(std::move(tr));
  }
  for (const char* role : kMarkerRoles) {
    if (!roles.count(role)) report->missing_roles.push_back(role);
  }
  report->markers = roles;
  AxisMap axes;
  if (map.axes) {
    axes = *map.axes;
  } else {
    axes = DetectAxes(lab, roles, SignedAxis{2, 1.0}, &report->axes_reason);
    report->axes_detected = true;
  }
  report->axes = axes.ToString();
  s.markers.time_s = time;
  for (const auto& tr : lab.markers) {
    MarkerTrajectory out;
    out.name = tr.name;
    out.position_m.reserve(n);
    for (const auto& p : tr.position_m) out.position_m.push_back(Valid(p) ? ToSession(p, axes) : Vec3{});
    s.markers.markers.push_back(std::move(out));
  }
  s.meta.marker_map = roles;

  // CoP per foot.
  FootCop* feet[2] = {&s.cop.left, &s.cop.right};
  bool any_cop = false;
  for (int f = 0; f < 2; ++f) {
    const CsvCopColumns& c = map.cop[f];
    if (!c.present()) continue;
    any_cop = true;
    std::array<const std::vector<double>*, 3> pos, force;
    for (size_t k = 0; k < 3; ++k) {
      pos[k] = &t.Column(c.lab_xyz[k]);
      force[k] = &t.Column(c.force_lab_xyz[k]);
    }
    feet[f]->cop_ml_m.resize(n);
    feet[f]->cop_ap_m.resize(n);
    feet[f]->force_vt_n.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const Vec3 p = ToSession(Vec3{(*pos[0])[i] * c.to_m, (*pos[1])[i] * c.to_m, (*pos[2])[i] * c.to_m}, axes);
      const Vec3 fv = ToSession(Vec3{(*force[0])[i], (*force[1])[i], (*force[2])[i]}, axes);
      feet[f]->force_vt_n[i] = fv.z;
      const bool loaded = fv.z >= map.min_vertical_force_n;
      feet[f]->cop_ml_m[i] = loaded ? p.x : kNaN;
      feet[f]->cop_ap_m[i] = loaded ? p.y : kNaN;
    }
  }
  if (any_cop && map.max_cop_to_foot_m) {
    // A foot's CoP lies under that foot; farther samples are combined or
    // corrupt CoPs of the other belt or both feet.
    const char* heels[2] = {"LHEE", "RHEE"};
    const char* toes[2] = {"LTOE", "RTOE"};
    for (int f = 0; f < 2; ++f) {
      if (!map.cop[f].present()) continue;
      const MarkerTrajectory* heel = RoleMarker(s.markers, roles, heels[f]);
      const MarkerTrajectory* toe = RoleMarker(s.markers, roles, toes[f]);
      if (!heel) {
        report->notes.push_back(std::string("cop.max_distance_to_foot_m: no ") + heels[f] +
                                " marker, " + (f == 0 ? "left" : "right") + " CoP kept unchecked");
        continue;
      }
      size_t dropped = 0, loaded = 0;
      for (size_t i = 0; i < n; ++i) {
        if (std::isnan(feet[f]->cop_ml_m[i])) continue;
        ++loaded;
        const double d = DistanceToSegment(feet[f]->cop_ml_m[i], feet[f]->cop_ap_m[i],
                                           heel->position_m[i], toe ? toe->position_m[i] : Vec3{});
        if (!(d <= *map.max_cop_to_foot_m)) {
          feet[f]->cop_ml_m[i] = feet[f]->cop_ap_m[i] = kNaN;
          ++dropped;
        }
      }
      std::ostringstream msg;
      msg << (f == 0 ? "left" : "right") << " CoP: " << dropped << " of " << loaded
          << " loaded samples farther than " << *map.max_cop_to_foot_m
          << " m from the foot markers dropped (NaN)";
      report->notes.push_back(msg.str());
    }
  }
  if (any_cop) {
    s.cop.time_s = time;
    for (FootCop* f : feet) {
      if (f->force_vt_n.empty()) {
        f->cop_ml_m.assign(n, kNaN);
        f->cop_ap_m.assign(n, kNaN);
        f->force_vt_n.assign(n, kNaN);
      }
    }
  } else {
    report->notes.push_back("no [cop] columns in the map: cop.csv has no force data");
  }

  // Ankle channels of one side -> prosthesis log.
  FinishMeta(&s, map, rate);
  const Side side = options.ankle_side ? *options.ankle_side : s.meta.subject.prosthetic_side;
  const int si = side == Side::kLeft ? 0 : 1;
  if (map.ankle[si]) {
    const CsvAnkleColumns& a = *map.ankle[si];
    const auto& angle = t.Column(a.angle.column);
    const auto& moment = t.Column(a.moment.column);
    s.prosthesis.time_s = time;
    s.prosthesis.ankle_angle_rad.resize(n);
    s.prosthesis.ankle_moment_nm.resize(n);
    for (size_t i = 0; i < n; ++i) {
      s.prosthesis.ankle_angle_rad[i] = a.angle.ToSi(angle[i]);
      s.prosthesis.ankle_moment_nm[i] = a.moment.ToSi(moment[i]);
    }
    s.prosthesis.motor_position_m.assign(n, kNaN);
    s.prosthesis.tibia_gyro_rad_per_s.assign(n, kNaN);
    s.meta.subject.prosthetic_side = side;
    report->notes.push_back(std::string("prosthesis.csv holds the ") + ToString(side) +
                            " ankle (angle " + a.angle.column + ", moment " + a.moment.column +
                            "); motor position and gyro are absent");
  } else if (map.ankle[0] || map.ankle[1]) {
    report->notes.push_back(std::string("no ankle channels for the ") + ToString(side) + " side");
  }

  // Events.
  if (map.events == EventSource::kCsv) {
    s.recorded_events = EventsFromCsv(data_dir / map.events_file, map);
  } else if (map.events == EventSource::kDetect || map.events == EventSource::kRecorded) {
    report->notes.push_back("events: none in a CSV table; detected at analysis (gait/events.h)");
  }
  report->events = s.recorded_events.size();

  // Speed.
  if (map.speed_m_per_s) {
    s.meta.speed_m_per_s = *map.speed_m_per_s;
    report->speed_source = "map";
  } else if (!map.speed_columns.empty()) {
    std::vector<double> all;
    for (const auto& c : map.speed_columns) {
      const auto& v = t.Column(c);
      all.insert(all.end(), v.begin(), v.end());
    }
    s.meta.speed_m_per_s = Median(all);
    report->speed_source = "median of the belt-speed columns";
  } else {
    report->speed_source = "unknown (default kept)";
  }
  report->speed_m_per_s = s.meta.speed_m_per_s;
  if (s.meta.notes.empty()) s.meta.notes = "imported from " + std::filesystem::path(t.path).filename().string();
  return s;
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
