#include "datasets/column_map.h"

#include <algorithm>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "datasets/number_rule.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

class MapParser {
 public:
  explicit MapParser(std::string name) : name_(std::move(name)) {}

  [[noreturn]] void Fail(const toml::node* node, const std::string& key,
                         const std::string& what) const {
    std::ostringstream msg;
    msg << name_;
    if (node) msg << ":" << node->source().begin.line << ":" << node->source().begin.column;
    msg << ": " << key << ": " << what;
    throw InputError(msg.str());
  }

  // Rejects keys the map does not define (a typo must not be ignored).
  void OnlyKeys(const toml::table& t, const std::string& where,
                const std::set<std::string>& allowed) const {
    for (const auto& [k, v] : t) {
      if (!allowed.count(std::string(k.str()))) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        Fail(&v, where + std::string(where.empty() ? "" : ".") + std::string(k.str()),
             "unknown key (expected one of: " + list + ")");
      }
    }
  }

  std::string String(const toml::node& n, const std::string& key) const {
    if (auto s = n.value<std::string>()) return *s;
    Fail(&n, key, "expected a string");
  }
  double Number(const toml::node& n, const std::string& key) const {
    if (n.is_integer() || n.is_floating_point()) {
      const double v = *n.value<double>();
      const std::string problem = NumberProblem(v, PlausibleRangeOf(key));
      if (!problem.empty()) Fail(&n, key, CompactNumber(v) + " " + problem);
      return v;
    }
    Fail(&n, key, "expected a number");
  }
  const toml::table& Table(const toml::node& n, const std::string& key) const {
    if (const auto* t = n.as_table()) return *t;
    Fail(&n, key, "expected a table");
  }

  double LengthUnit(const toml::node& n, const std::string& key) const {
    const std::string u = String(n, key);
    if (u == "m") return 1.0;
    if (u == "mm") return units::MmToM(1.0);
    Fail(&n, key, "'" + u + "', expected 'm' or 'mm'");
  }
  double AngleUnit(const toml::node& n, const std::string& key) const {
    const std::string u = String(n, key);
    if (u == "rad") return 1.0;
    if (u == "deg") return units::DegToRad(1.0);
    Fail(&n, key, "'" + u + "', expected 'rad' or 'deg'");
  }
  double MomentUnit(const toml::node& n, const std::string& key) const {
    const std::string u = String(n, key);
    if (u == "N.m" || u == "Nm" || u == "N·m" || u == "N m") return 1.0;
    if (u == "Nmm" || u == "N.mm") return units::MmToM(1.0);  // N·mm -> N·m
    Fail(&n, key, "'" + u + "', expected 'N.m' or 'Nmm'");
  }

  ColumnChannel Channel(const toml::node& n, const std::string& key, bool angle) const {
    const toml::table& t = Table(n, key);
    OnlyKeys(t, key, {"column", "output", "component", "unit", "sign", "offset"});
    ColumnChannel c;
    const toml::node* col = t.get("column");
    const toml::node* out = t.get("output");
    if (col && out) Fail(out, key + ".output", "give either column (CSV) or output (Nexus), not both");
    if (!col && !out) Fail(&n, key + ".column", "missing (or output, a Nexus Model Output)");
    if (out) {
      // The export's unit row gives the unit; an offset would be in a unit
      // the map does not state.
      c.output = String(*out, key + ".output");
      if (const toml::node* k = t.get("component")) c.component = String(*k, key + ".component");
      if (const toml::node* u = t.get("unit")) Fail(u, key + ".unit", "not with output: the export's unit row gives it");
      if (const toml::node* o = t.get("offset")) Fail(o, key + ".offset", "not with output");
    } else {
      if (const toml::node* k = t.get("component")) Fail(k, key + ".component", "only with output (Nexus)");
      c.column = String(*col, key + ".column");
      const toml::node* unit = t.get("unit");
      if (!unit) Fail(&n, key + ".unit", angle ? "missing (rad or deg)" : "missing (N.m or Nmm)");
      c.to_si = angle ? AngleUnit(*unit, key + ".unit") : MomentUnit(*unit, key + ".unit");
    }
    if (const toml::node* s = t.get("sign")) {
      const std::string v = String(*s, key + ".sign");
      // Sessions: angle dorsiflexion-positive, moment plantarflexion-positive.
      if (v == "dorsiflexion_positive") c.sign = angle ? 1.0 : -1.0;
      else if (v == "plantarflexion_positive") c.sign = angle ? -1.0 : 1.0;
      else Fail(s, key + ".sign", "'" + v + "', expected 'dorsiflexion_positive' or 'plantarflexion_positive'");
    } else {
      Fail(&n, key + ".sign", "missing (dorsiflexion_positive or plantarflexion_positive)");
    }
    if (const toml::node* o = t.get("offset")) c.offset = Number(*o, key + ".offset");
    return c;
  }

  std::array<std::string, 3> Xyz(const toml::table& t, const toml::node& n, const std::string& key,
                                 const char* prefix) const {
    std::array<std::string, 3> out;
    const char* axes[3] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      const std::string k = std::string(prefix) + axes[i];
      const toml::node* v = t.get(k);
      if (!v) Fail(&n, key + "." + k, "missing column name");
      out[static_cast<size_t>(i)] = String(*v, key + "." + k);
    }
    return out;
  }

 private:
  std::string name_;
};

bool IsRole(const std::string& k) {
  return std::find_if(kMarkerRoles.begin(), kMarkerRoles.end(),
                      [&](const char* r) { return k == r; }) != kMarkerRoles.end();
}

}  // namespace

SignedAxis ParseSignedAxis(const std::string& text, const std::string& where) {
  if (text.size() == 2 && (text[0] == '+' || text[0] == '-')) {
    const char a = static_cast<char>(std::tolower(static_cast<unsigned char>(text[1])));
    if (a >= 'x' && a <= 'z') return SignedAxis{a - 'x', text[0] == '-' ? -1.0 : 1.0};
  }
  throw InputError(where + ": '" + text + "', expected a signed lab axis such as +x, -y, +z");
}

bool AxisMap::IsValid(std::string* error) const {
  const SignedAxis a[3] = {ml, ap, vt};
  bool seen[3] = {false, false, false};
  for (const auto& s : a) {
    if (s.lab_axis < 0 || s.lab_axis > 2 || (s.sign != 1.0 && s.sign != -1.0)) {
      if (error) *error = "axis out of range: " + ToString();
      return false;
    }
    seen[s.lab_axis] = true;
  }
  if (!(seen[0] && seen[1] && seen[2])) {
    if (error) *error = "each lab axis must be used once: " + ToString();
    return false;
  }
  // Right-handed: ml × ap = vt. Build the unit vectors and check.
  double e[3][3] = {};
  for (int i = 0; i < 3; ++i) e[i][a[i].lab_axis] = a[i].sign;
  const double cx = e[0][1] * e[1][2] - e[0][2] * e[1][1];
  const double cy = e[0][2] * e[1][0] - e[0][0] * e[1][2];
  const double cz = e[0][0] * e[1][1] - e[0][1] * e[1][0];
  if (cx != e[2][0] || cy != e[2][1] || cz != e[2][2]) {
    if (error) *error = "not right-handed (ml x ap must equal vt): " + ToString();
    return false;
  }
  return true;
}

std::string AxisMap::ToString() const {
  auto f = [](const SignedAxis& s) {
    return std::string(s.sign < 0 ? "-" : "+") + static_cast<char>('x' + s.lab_axis);
  };
  return "ml=" + f(ml) + " ap=" + f(ap) + " vt=" + f(vt);
}

ImportMap ParseImportMap(const std::string& toml_text, const std::string& name) {
  toml::table root;
  try {
    root = toml::parse(toml_text, name);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << name << ":" << e.source().begin.line << ":" << e.source().begin.column << ": "
        << e.description();
    throw InputError(msg.str());
  }
  MapParser p(name);
  ImportMap m;
  m.path = name;
  p.OnlyKeys(root, "", {"format", "notes", "subject", "markers", "axes", "plates", "cop", "csv",
                        "prosthesis", "events", "speed_m_per_s", "mos_ap"});
  if (const toml::node* n = root.get("format")) {
    const std::string f = p.String(*n, "format");
    if (f == "c3d") m.format = RecordingFormat::kC3d;
    else if (f == "csv") m.format = RecordingFormat::kCsv;
    else if (f == "nexus") m.format = RecordingFormat::kNexus;
    else p.Fail(n, "format", "'" + f + "', expected 'c3d', 'csv' or 'nexus'");
  }
  if (const toml::node* n = root.get("notes")) m.notes = p.String(*n, "notes");
  if (const toml::node* n = root.get("mos_ap")) {
    const std::string f = p.String(*n, "mos_ap");
    if (f != "paper" && f != "treadmill") {
      p.Fail(n, "mos_ap", "'" + f + "', expected 'paper' (eq. 6 in the lab frame) or 'treadmill' "
                          "(Hof: the belt speed added to the CoM velocity)");
    }
    m.mos_ap = f;
  }
  if (const toml::node* n = root.get("speed_m_per_s")) {
    const double v = p.Number(*n, "speed_m_per_s");
    if (!(v > 0.0 && v < 5.0)) p.Fail(n, "speed_m_per_s", CompactNumber(v) + ", expected in (0, 5) m/s");
    m.speed_m_per_s = v;
  }

  if (const toml::node* n = root.get("subject")) {
    const toml::table& t = p.Table(*n, "subject");
    p.OnlyKeys(t, "subject", {"id", "mass_kg", "leg_length_m", "prosthetic_side"});
    if (const toml::node* v = t.get("id")) {
      m.subject.id = p.String(*v, "subject.id");
      m.subject_id_given = true;
    }
    if (const toml::node* v = t.get("mass_kg")) {
      m.subject.mass_kg = p.Number(*v, "subject.mass_kg");
      if (!(m.subject.mass_kg > 10.0 && m.subject.mass_kg < 300.0)) {
        p.Fail(v, "subject.mass_kg", CompactNumber(m.subject.mass_kg) + ", expected 10..300 kg");
      }
      m.mass_given = true;
    }
    if (const toml::node* v = t.get("leg_length_m")) {
      m.subject.leg_length_m = p.Number(*v, "subject.leg_length_m");
      if (!(m.subject.leg_length_m > 0.3 && m.subject.leg_length_m < 1.5)) {
        p.Fail(v, "subject.leg_length_m", CompactNumber(m.subject.leg_length_m) + ", expected 0.3..1.5 m");
      }
      m.leg_length_given = true;
    }
    if (const toml::node* v = t.get("prosthetic_side")) {
      const std::string s = p.String(*v, "subject.prosthetic_side");
      if (s == "left") m.subject.prosthetic_side = Side::kLeft;
      else if (s == "right") m.subject.prosthetic_side = Side::kRight;
      else p.Fail(v, "subject.prosthetic_side", "'" + s + "', expected 'left' or 'right'");
      m.side_given = true;
    }
  }

  if (const toml::node* n = root.get("markers")) {
    const toml::table& t = p.Table(*n, "markers");
    for (const auto& [k, v] : t) {
      const std::string role(k.str());
      const std::string key = "markers." + role;
      if (!IsRole(role)) {
        p.Fail(&v, key, "unknown marker role (expected LASI, RASI, LPSI, RPSI, LHEE, RHEE, LTOE, RTOE)");
      }
      if (v.is_string()) {
        m.marker_names[role] = p.String(v, key);
      } else {
        const toml::table& mt = p.Table(v, key);
        p.OnlyKeys(mt, key, {"x", "y", "z", "unit", "name"});
        CsvMarkerColumns c;
        c.lab_xyz = p.Xyz(mt, v, key, "");
        const toml::node* u = mt.get("unit");
        if (!u) p.Fail(&v, key + ".unit", "missing (m or mm)");
        c.to_m = p.LengthUnit(*u, key + ".unit");
        c.name = role;
        if (const toml::node* nm = mt.get("name")) c.name = p.String(*nm, key + ".name");
        m.csv_markers[role] = c;
      }
    }
  }

  if (const toml::node* n = root.get("axes")) {
    const toml::table& t = p.Table(*n, "axes");
    p.OnlyKeys(t, "axes", {"ml", "ap", "vt"});
    AxisMap a;
    SignedAxis* dst[3] = {&a.ml, &a.ap, &a.vt};
    const char* keys[3] = {"ml", "ap", "vt"};
    for (int i = 0; i < 3; ++i) {
      const toml::node* v = t.get(keys[i]);
      if (!v) p.Fail(n, std::string("axes.") + keys[i], "missing (give all three, or omit [axes] to detect)");
      const std::string where = name + ":" + std::to_string(v->source().begin.line) + ": axes." + keys[i];
      *dst[i] = ParseSignedAxis(p.String(*v, std::string("axes.") + keys[i]), where);
    }
    std::string why;
    if (!a.IsValid(&why)) p.Fail(n, "axes", why);
    m.axes = a;
  }

  if (const toml::node* n = root.get("plates")) {
    const toml::table& t = p.Table(*n, "plates");
    p.OnlyKeys(t, "plates", {"min_vertical_force_n", "feet"});
    if (const toml::node* v = t.get("min_vertical_force_n")) {
      m.min_vertical_force_n = p.Number(*v, "plates.min_vertical_force_n");
      if (!(m.min_vertical_force_n >= 1.0 && m.min_vertical_force_n <= 200.0)) {
        p.Fail(v, "plates.min_vertical_force_n", CompactNumber(m.min_vertical_force_n) + ", expected 1..200 N");
      }
    }
    if (const toml::node* v = t.get("feet")) {
      const toml::array* arr = v->as_array();
      if (!arr) p.Fail(v, "plates.feet", "expected an array of auto|left|right|none");
      for (const auto& e : *arr) {
        const std::string s = p.String(e, "plates.feet");
        if (s == "auto") m.plate_feet.push_back(PlateFoot::kAuto);
        else if (s == "left") m.plate_feet.push_back(PlateFoot::kLeft);
        else if (s == "right") m.plate_feet.push_back(PlateFoot::kRight);
        else if (s == "none") m.plate_feet.push_back(PlateFoot::kNone);
        else p.Fail(&e, "plates.feet", "'" + s + "', expected auto, left, right or none");
      }
    }
  }

  if (const toml::node* n = root.get("cop")) {
    const toml::table& t = p.Table(*n, "cop");
    p.OnlyKeys(t, "cop", {"left", "right", "max_distance_to_foot_m"});
    if (const toml::node* v = t.get("max_distance_to_foot_m")) {
      const double d = p.Number(*v, "cop.max_distance_to_foot_m");
      if (!(d > 0.0 && d <= 1.0)) {
        p.Fail(v, "cop.max_distance_to_foot_m", CompactNumber(d) + ", expected in (0, 1] m");
      }
      m.max_cop_to_foot_m = d;
    }
    for (int s = 0; s < 2; ++s) {
      const char* side = s == 0 ? "left" : "right";
      const toml::node* v = t.get(side);
      if (!v) continue;
      const std::string key = std::string("cop.") + side;
      const toml::table& ct = p.Table(*v, key);
      p.OnlyKeys(ct, key, {"x", "y", "z", "unit", "force_x", "force_y", "force_z", "force_vertical"});
      CsvCopColumns& c = m.cop[s];
      if (const toml::node* fv = ct.get("force_vertical")) {
        // A force mat: vertical force and a 2-D CoP (the vertical CoP axis
        // may be left out).
        c.force_vertical = p.String(*fv, key + ".force_vertical");
        for (const char* k : {"force_x", "force_y", "force_z"}) {
          if (const toml::node* f = ct.get(k)) {
            p.Fail(f, key + "." + k, "not with force_vertical (give force_x/y/z or force_vertical)");
          }
        }
        size_t given = 0;
        const char* axes[3] = {"x", "y", "z"};
        for (size_t i = 0; i < 3; ++i) {
          if (const toml::node* a = ct.get(axes[i])) {
            c.lab_xyz[i] = p.String(*a, key + "." + axes[i]);
            ++given;
          }
        }
        if (given < 2) p.Fail(v, key, "at least two CoP columns (x, y, z in lab axes)");
      } else {
        c.lab_xyz = p.Xyz(ct, *v, key, "");
        c.force_lab_xyz = p.Xyz(ct, *v, key, "force_");
      }
      const toml::node* u = ct.get("unit");
      if (!u) p.Fail(v, key + ".unit", "missing (m or mm)");
      c.to_m = p.LengthUnit(*u, key + ".unit");
    }
  }

  if (const toml::node* n = root.get("csv")) {
    const toml::table& t = p.Table(*n, "csv");
    p.OnlyKeys(t, "csv", {"time_column", "time_unit", "speed_columns"});
    if (const toml::node* v = t.get("time_column")) m.time_column = p.String(*v, "csv.time_column");
    if (const toml::node* v = t.get("time_unit")) {
      const std::string u = p.String(*v, "csv.time_unit");
      if (u == "s") m.time_to_s = 1.0;
      else if (u == "ms") m.time_to_s = 1e-3;
      else p.Fail(v, "csv.time_unit", "'" + u + "', expected 's' or 'ms'");
    }
    if (const toml::node* v = t.get("speed_columns")) {
      const toml::array* arr = v->as_array();
      if (!arr) p.Fail(v, "csv.speed_columns", "expected an array of column names");
      for (const auto& e : *arr) m.speed_columns.push_back(p.String(e, "csv.speed_columns"));
    }
  }

  if (const toml::node* n = root.get("prosthesis")) {
    const toml::table& t = p.Table(*n, "prosthesis");
    p.OnlyKeys(t, "prosthesis", {"left", "right"});
    for (int s = 0; s < 2; ++s) {
      const char* side = s == 0 ? "left" : "right";
      const toml::node* v = t.get(side);
      if (!v) continue;
      const std::string key = std::string("prosthesis.") + side;
      const toml::table& at = p.Table(*v, key);
      p.OnlyKeys(at, key, {"ankle_angle", "ankle_moment"});
      const toml::node* a = at.get("ankle_angle");
      const toml::node* mo = at.get("ankle_moment");
      if (!a) p.Fail(v, key + ".ankle_angle", "missing");
      if (!mo) p.Fail(v, key + ".ankle_moment", "missing");
      CsvAnkleColumns c;
      c.angle = p.Channel(*a, key + ".ankle_angle", true);
      c.moment = p.Channel(*mo, key + ".ankle_moment", false);
      m.ankle[s] = c;
    }
  }

  if (const toml::node* n = root.get("events")) {
    const toml::table& t = p.Table(*n, "events");
    p.OnlyKeys(t, "events", {"source", "file", "left_foot_strike", "right_foot_strike",
                             "left_toe_off", "right_toe_off"});
    if (const toml::node* v = t.get("source")) {
      const std::string s = p.String(*v, "events.source");
      if (s == "recorded") m.events = EventSource::kRecorded;
      else if (s == "csv") m.events = EventSource::kCsv;
      else if (s == "detect") m.events = EventSource::kDetect;
      else if (s == "none") m.events = EventSource::kNone;
      else p.Fail(v, "events.source", "'" + s + "', expected recorded, csv, detect or none");
    }
    if (const toml::node* v = t.get("file")) m.events_file = p.String(*v, "events.file");
    const char* keys[2][2] = {{"left_foot_strike", "left_toe_off"},
                              {"right_foot_strike", "right_toe_off"}};
    for (int s = 0; s < 2; ++s) {
      for (int k = 0; k < 2; ++k) {
        if (const toml::node* v = t.get(keys[s][k])) {
          m.event_columns[s][k] = p.String(*v, std::string("events.") + keys[s][k]);
        }
      }
    }
    if (m.events == EventSource::kCsv && m.events_file.empty()) {
      p.Fail(n, "events.file", "required when events.source = \"csv\"");
    }
  }
  return m;
}

ImportMap ReadImportMap(const std::filesystem::path& path) {
  return ParseImportMap(ReadFile(path), path.string());
}

}  // namespace ankletune::datasets
