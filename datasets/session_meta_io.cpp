// session.toml: parsing with toml++ and validation of every field (schema in
// datasets/README.md), and writing it back.
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "datasets/session_io.h"
#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

std::string Where(const std::string& name, const toml::source_region& src) {
  return name + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
}

std::string FormatNumber(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.15g", v);
  return buf;
}

std::string Describe(const toml::node& node) {
  if (const auto* s = node.as_string()) return "\"" + s->get() + "\"";
  if (const auto* i = node.as_integer()) return std::to_string(i->get());
  if (const auto* f = node.as_floating_point()) return FormatNumber(f->get());
  if (const auto* b = node.as_boolean()) return b->get() ? "true" : "false";
  if (node.is_table()) return "a table";
  if (node.is_array()) return "an array";
  return "a value";
}

// One TOML table: hands out fields by name, remembers which were used and
// rejects the rest, so a misspelt key is an error instead of a silent default.
constexpr const char* kAssumableKeys =
    "\"subject.mass_kg\", \"subject.leg_length_m\", \"subject.prosthetic_side\", \"speed_m_per_s\"";

class TableReader {
 public:
  TableReader(const toml::table& table, std::string file, std::string prefix)
      : table_(table), file_(std::move(file)), prefix_(std::move(prefix)) {}

  const toml::node* Find(const std::string& key) {
    used_.insert(key);
    return table_.get(key);
  }

  std::string Field(const std::string& key) const {
    return prefix_.empty() ? key : "[" + prefix_ + "] " + key;
  }

  [[noreturn]] void Fail(const toml::node& node, const std::string& key,
                         const std::string& expected) const {
    throw InputError(Where(file_, node.source()) + ": " + Field(key) + ": " +
                     Describe(node) + ", expected " + expected);
  }

  [[noreturn]] void FailMissing(const std::string& key, const std::string& expected) const {
    const std::string where =
        prefix_.empty() ? file_ : Where(file_, table_.source());
    throw InputError(where + ": missing " + Field(key) + " (" + expected + ")");
  }

  // A number in [lo, hi]; integers are accepted as numbers.
  std::optional<double> Number(const std::string& key, double lo, double hi,
                               const std::string& unit, bool required) {
    const std::string expected = "a number in " + FormatNumber(lo) + ".." +
                                 FormatNumber(hi) + (unit.empty() ? "" : " " + unit);
    const toml::node* node = Find(key);
    if (!node) {
      if (required) FailMissing(key, expected);
      return std::nullopt;
    }
    const std::optional<double> v = node->value<double>();
    if (!v || !(node->is_integer() || node->is_floating_point())) Fail(*node, key, expected);
    if (!std::isfinite(*v) || *v < lo || *v > hi) Fail(*node, key, expected);
    return v;
  }

  std::optional<std::string> String(const std::string& key, bool required,
                                    const std::vector<std::string>& allowed = {}) {
    std::string expected = "a string";
    if (!allowed.empty()) {
      expected = "one of";
      for (size_t i = 0; i < allowed.size(); ++i) {
        expected += (i ? ", \"" : " \"") + allowed[i] + "\"";
      }
    }
    const toml::node* node = Find(key);
    if (!node) {
      if (required) FailMissing(key, expected);
      return std::nullopt;
    }
    const auto* s = node->as_string();
    if (!s) Fail(*node, key, expected);
    if (!allowed.empty()) {
      bool ok = false;
      for (const auto& a : allowed) ok = ok || a == s->get();
      if (!ok) Fail(*node, key, expected);
    }
    return s->get();
  }

  // Every key not asked for is an error naming it.
  void RejectUnknown(const std::string& known) const {
    for (const auto& [key, node] : table_) {
      const std::string k(key.str());
      if (!used_.count(k)) {
        throw InputError(Where(file_, key.source()) + ": unknown key " + Field(k) +
                         " (known: " + known + ")");
      }
    }
  }

 private:
  const toml::table& table_;
  std::string file_;
  std::string prefix_;
  std::set<std::string> used_;
};

// A sub-table, or nullptr if absent; a non-table value is an error.
const toml::table* SubTable(TableReader& root, const std::string& key, bool required,
                            const std::string& file) {
  const toml::node* node = root.Find(key);
  if (!node) {
    if (required) throw InputError(file + ": missing table [" + key + "]");
    return nullptr;
  }
  if (!node->is_table()) root.Fail(*node, key, "a table [" + key + "]");
  return node->as_table();
}

double TerrainStiffness(TableReader& r, const std::string& key) {
  const std::string expected = "\"rigid\" or a stiffness in kN/m (number in 0.1..100000)";
  const toml::node* node = r.Find(key);
  if (!node) r.FailMissing(key, expected);
  if (const auto* s = node->as_string()) {
    if (s->get() == "rigid") return std::numeric_limits<double>::infinity();
    r.Fail(*node, key, expected);
  }
  const std::optional<double> v = node->value<double>();
  if (!v || !(node->is_integer() || node->is_floating_point()) || !(*v >= 0.1) ||
      !(*v <= 100000.0)) {
    r.Fail(*node, key, expected);
  }
  return units::KnPerMToNPerM(*v);
}

std::string TomlString(const std::string& s) {
  std::ostringstream out;
  out << toml::value<std::string>(s);
  return out.str();
}

std::string TomlNumber(double v) {
  // Always with a decimal point so it reads back as a float.
  std::string s = FormatNumber(v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

}  // namespace

SessionMeta ParseSessionMeta(const std::string& toml_text, const std::string& name) {
  toml::table doc;
  try {
    doc = toml::parse(toml_text, name);
  } catch (const toml::parse_error& e) {
    throw InputError(Where(name, e.source()) + ": " + std::string(e.description()));
  }
  SessionMeta meta;
  TableReader root(doc, name, "");

  const toml::table* subject = SubTable(root, "subject", true, name);
  {
    TableReader r(*subject, name, "subject");
    const auto id = r.String("id", true);
    if (id->empty()) r.Fail(*subject->get("id"), "id", "a non-empty subject id");
    meta.subject.id = *id;
    meta.subject.mass_kg = *r.Number("mass_kg", 10.0, 300.0, "kg", true);
    meta.subject.leg_length_m = *r.Number("leg_length_m", 0.3, 1.5, "m", true);
    meta.subject.prosthetic_side =
        *r.String("prosthetic_side", true, {"left", "right"}) == "left" ? Side::kLeft
                                                                          : Side::kRight;
    r.RejectUnknown("id, mass_kg, leg_length_m, prosthetic_side");
  }

  const toml::table* controller = SubTable(root, "controller", true, name);
  {
    TableReader r(*controller, name, "controller");
    const std::string kind = *r.String("kind", true, {"tibia", "admittance", "none"});
    meta.controller.kind = kind == "tibia"        ? ControllerKind::kTibia
                           : kind == "admittance" ? ControllerKind::kAdmittance
                                                  : ControllerKind::kNone;
    const bool ac = meta.controller.kind == ControllerKind::kAdmittance;
    // K_d divides the moment in eq. 6 (q_d = q_e + M/K_d): an admittance
    // session needs a positive one.
    if (const auto k = r.Number("k_d_nm_per_deg", ac ? 0.1 : 0.0, 200.0, "N·m/deg", ac)) {
      meta.controller.k_d_nm_per_rad = units::NmPerDegToNmPerRad(*k);
    }
    if (const auto k = r.Number("feedback_gain_k", 0.0, 100.0, "", false)) {
      meta.controller.feedback_gain_k = *k;
    }
    if (const auto b = r.Number("b_d_nms_per_deg", 0.0, 100.0, "N·m·s/deg", false)) {
      meta.controller.b_d_nms_per_rad = units::NmsPerDegToNmsPerRad(*b);
    }
    r.RejectUnknown("kind, k_d_nm_per_deg, feedback_gain_k, b_d_nms_per_deg");
  }

  const toml::table* terrain = SubTable(root, "terrain", true, name);
  std::optional<double> terrain_speed;
  {
    TableReader r(*terrain, name, "terrain");
    meta.terrain.k_left_n_per_m = TerrainStiffness(r, "left");
    meta.terrain.k_right_n_per_m = TerrainStiffness(r, "right");
    terrain_speed = r.Number("speed_m_per_s", 0.0, 10.0, "m/s", false);
    r.RejectUnknown("left, right, speed_m_per_s");
  }
  const auto speed = root.Number("speed_m_per_s", 0.0, 10.0, "m/s", false);
  if (speed && terrain_speed) {
    throw InputError(name + ": speed_m_per_s given both at the top level and in [terrain]; "
                            "expected one");
  }
  if (!speed && !terrain_speed) {
    throw InputError(name + ": missing speed_m_per_s (a number in 0..10 m/s, top level)");
  }
  meta.speed_m_per_s = speed ? *speed : *terrain_speed;

  const toml::table* rates = SubTable(root, "rates", true, name);
  {
    TableReader r(*rates, name, "rates");
    meta.prosthesis_rate_hz = *r.Number("prosthesis_hz", 1.0, 100000.0, "Hz", true);
    meta.marker_rate_hz = *r.Number("markers_hz", 1.0, 100000.0, "Hz", true);
    meta.cop_rate_hz = *r.Number("cop_hz", 1.0, 100000.0, "Hz", true);
    r.RejectUnknown("prosthesis_hz, markers_hz, cop_hz");
  }

  if (const toml::table* markers = SubTable(root, "markers", false, name)) {
    for (const auto& [key, node] : *markers) {
      const auto* s = node.as_string();
      const std::string role(key.str());
      if (!s || s->get().empty()) {
        throw InputError(Where(name, node.source()) + ": [markers] " + role + ": " +
                         Describe(node) + ", expected the marker's name in markers.csv");
      }
      meta.marker_map[role] = s->get();
    }
  }
  if (const auto source =
          root.String("source", false, {"recorded", "simulated", "synthetic", "imported"})) {
    meta.source = *source;
  }
  if (const auto notes = root.String("notes", false)) meta.notes = *notes;
  if (const auto mos_ap = root.String("mos_ap", false, {"paper", "treadmill"})) meta.mos_ap = *mos_ap;
  if (const toml::node* a = root.Find("assumed")) {
    const std::string expected = "an array of assumed keys among " + std::string(kAssumableKeys);
    const toml::array* arr = a->as_array();
    if (!arr) root.Fail(*a, "assumed", expected);
    for (const toml::node& e : *arr) {
      const auto* s = e.as_string();
      if (!s || std::string(kAssumableKeys).find("\"" + s->get() + "\"") == std::string::npos) {
        root.Fail(e, "assumed", expected);
      }
      meta.assumed.push_back(s->get());
    }
  }
  root.RejectUnknown("subject, controller, terrain, rates, markers, speed_m_per_s, "
                     "source, notes, assumed, mos_ap");
  return meta;
}

SessionMeta ReadSessionMeta(const std::filesystem::path& toml_path) {
  if (!std::filesystem::exists(toml_path)) {
    throw InputError(toml_path.string() + ": missing file");
  }
  return ParseSessionMeta(ReadFile(toml_path), toml_path.string());
}

std::string FormatSessionMeta(const SessionMeta& meta) {
  const auto terrain = [](double k_n_per_m) {
    return std::isinf(k_n_per_m) ? TomlString("rigid")
                                 : TomlNumber(units::NPerMToKnPerM(k_n_per_m));
  };
  std::ostringstream out;
  out << "# ankletune session (schema: datasets/README.md)\n";
  out << "speed_m_per_s = " << TomlNumber(meta.speed_m_per_s) << "\n";
  out << "source = " << TomlString(meta.source) << "\n";
  out << "notes = " << TomlString(meta.notes) << "\n";
  if (meta.mos_ap != "paper") {
    out << "mos_ap = " << TomlString(meta.mos_ap) << "  # XcoM_AP with the belt speed added (Hof)\n";
  }
  if (!meta.assumed.empty()) {
    out << "assumed = [";
    for (size_t i = 0; i < meta.assumed.size(); ++i) out << (i ? ", " : "") << TomlString(meta.assumed[i]);
    out << "]  # not in the recording, the map or a flag: defaults\n";
  }
  out << "\n";
  out << "[subject]\n";
  out << "id = " << TomlString(meta.subject.id) << "\n";
  out << "mass_kg = " << TomlNumber(meta.subject.mass_kg) << "\n";
  out << "leg_length_m = " << TomlNumber(meta.subject.leg_length_m) << "\n";
  out << "prosthetic_side = " << TomlString(ToString(meta.subject.prosthetic_side)) << "\n\n";
  out << "[controller]\n";
  out << "kind = " << TomlString(ToString(meta.controller.kind)) << "\n";
  out << "k_d_nm_per_deg = "
      << TomlNumber(units::NmPerRadToNmPerDeg(meta.controller.k_d_nm_per_rad)) << "\n";
  out << "feedback_gain_k = " << TomlNumber(meta.controller.feedback_gain_k) << "\n";
  out << "b_d_nms_per_deg = "
      << TomlNumber(units::NmsPerRadToNmsPerDeg(meta.controller.b_d_nms_per_rad)) << "\n\n";
  out << "[terrain]  # \"rigid\" or kN/m\n";
  out << "left = " << terrain(meta.terrain.k_left_n_per_m) << "\n";
  out << "right = " << terrain(meta.terrain.k_right_n_per_m) << "\n\n";
  out << "[rates]\n";
  out << "prosthesis_hz = " << TomlNumber(meta.prosthesis_rate_hz) << "\n";
  out << "markers_hz = " << TomlNumber(meta.marker_rate_hz) << "\n";
  out << "cop_hz = " << TomlNumber(meta.cop_rate_hz) << "\n";
  if (!meta.marker_map.empty()) {
    out << "\n[markers]  # role = name in markers.csv\n";
    for (const auto& [role, marker] : meta.marker_map) {
      // Bare keys cannot hold every name; quote them always.
      out << TomlString(role) << " = " << TomlString(marker) << "\n";
    }
  }
  return out.str();
}

}  // namespace ankletune::datasets
