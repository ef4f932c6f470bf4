// LoadSimulationConfig: the simulation config file (format in
// simulation_config.h), parsed with toml++ and checked key by key.
#include <cmath>
#include <cstring>
#include <limits>
#include <set>
#include <sstream>
#include <string>

#include <toml++/toml.h>

#include "datasets/atomic_file.h"
#include "datasets/number_rule.h"
#include "datasets/input_error.h"
#include "datasets/units.h"
#include "sim/simulation_config.h"

namespace ankletune::sim {
namespace {

using datasets::InputError;

std::string At(const std::string& file, const toml::node& node) {
  std::ostringstream os;
  os << file << ":" << node.source().begin.line << ":" << node.source().begin.column;
  return os.str();
}

// Reads the keys of one [section], refusing any key it was not asked about.
class Section {
 public:
  Section(const toml::table* table, std::string file, std::string name)
      : table_(table), file_(std::move(file)), name_(std::move(name)) {}

  double Number(const std::string& key, double fallback) {
    const toml::node* node = Take(key);
    if (!node) return fallback;
    if (auto v = node->value<double>()) {
      datasets::RequireNumber(*v, {}, At(file_, *node), name_ + "." + key,
                              datasets::PlausibleRangeOf(key));
      return *v;
    }
    throw InputError(At(file_, *node) + ": " + name_ + "." + key + ": expected a number");
  }
  // A stiffness in kN/m or the string "rigid"; returns N/m (+inf if rigid).
  double Stiffness(const std::string& key, double fallback_n_per_m) {
    const toml::node* node = Take(key);
    if (!node) return fallback_n_per_m;
    if (auto s = node->value<std::string>()) {
      if (*s == "rigid") return std::numeric_limits<double>::infinity();
      throw InputError(At(file_, *node) + ": " + name_ + "." + key + " = \"" + *s +
                       "\": expected \"rigid\" or a stiffness in kN/m");
    }
    if (auto v = node->value<double>()) {
      if (!(*v > 0.0))
        throw InputError(At(file_, *node) + ": " + name_ + "." + key + " = " +
                         std::to_string(*v) + ": stiffness must be positive (kN/m) or \"rigid\"");
      return datasets::units::KnPerMToNPerM(*v);
    }
    throw InputError(At(file_, *node) + ": " + name_ + "." + key +
                     ": expected \"rigid\" or a number (kN/m)");
  }
  long long Integer(const std::string& key, long long fallback) {
    const toml::node* node = Take(key);
    if (!node) return fallback;
    if (auto v = node->value_exact<int64_t>()) return *v;
    throw InputError(At(file_, *node) + ": " + name_ + "." + key + ": expected an integer");
  }
  std::string String(const std::string& key, const std::string& fallback) {
    const toml::node* node = Take(key);
    if (!node) return fallback;
    if (auto v = node->value_exact<std::string>()) return *v;
    throw InputError(At(file_, *node) + ": " + name_ + "." + key + ": expected a string");
  }
  const toml::node* Node(const std::string& key) { return table_ ? table_->get(key) : nullptr; }
  void RejectUnknown() const {
    if (!table_) return;
    for (auto&& [key, node] : *table_) {
      const std::string k(key.str());
      if (!taken_.count(k))
        throw InputError(At(file_, node) + ": unknown key '" + name_ + "." + k + "'");
    }
  }

 private:
  const toml::node* Take(const std::string& key) {
    taken_.insert(key);
    return table_ ? table_->get(key) : nullptr;
  }
  const toml::table* table_;
  std::string file_, name_;
  std::set<std::string> taken_;
};

}  // namespace

controllers::ParameterBlock ReadParameterImage(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path))
    throw InputError(path.string() + ": parameter image (LUTs) not found");
  const std::string bytes = datasets::ReadFile(path);
  // The block alone, or as `export --format bin` writes it: with its
  // firmware-compatibility trailer, which a simulation has no use for.
  if (bytes.size() != controllers::kParameterBlockSize &&
      bytes.size() != controllers::kParameterBlockSize + controllers::kParameterImageTrailerSize)
    throw InputError(path.string() + ": parameter image has " + std::to_string(bytes.size()) +
                     " bytes, expected " + std::to_string(controllers::kParameterBlockSize) +
                     " (a sealed parameter block, schema " +
                     std::to_string(controllers::kParameterSchemaVersion) + ") or " +
                     std::to_string(controllers::kParameterBlockSize +
                                    controllers::kParameterImageTrailerSize) +
                     " (with its firmware-compatibility trailer)");
  controllers::ParameterBlock block;
  std::memcpy(&block, bytes.data(), sizeof block);
  const controllers::ParameterFault fault = controllers::ValidateParameterBlock(block);
  if (fault != controllers::ParameterFault::kNone)
    throw InputError(path.string() + ": parameter image refused: " +
                     controllers::ParameterFaultName(fault));
  return block;
}

SimulationConfig LoadSimulationConfig(const std::filesystem::path& path) {
  namespace u = datasets::units;
  const std::string file = path.string();
  if (!std::filesystem::exists(path)) throw InputError(file + ": config file not found");
  toml::table doc;
  try {
    doc = toml::parse(datasets::ReadFile(path), file);
  } catch (const toml::parse_error& e) {
    std::ostringstream os;
    os << file << ":" << e.source().begin.line << ":" << e.source().begin.column << ": "
       << e.description();
    throw InputError(os.str());
  }
  static const std::set<std::string> kSections = {"subject", "terrain", "walking",
                                                  "controller", "trial", "model"};
  for (auto&& [key, node] : doc) {
    const std::string k(key.str());
    if (!kSections.count(k)) throw InputError(At(file, node) + ": unknown section '" + k + "'");
    if (!node.is_table()) throw InputError(At(file, node) + ": '" + k + "' must be a table");
  }
  auto section = [&](const char* name) { return Section(doc[name].as_table(), file, name); };

  SimulationConfig c;
  Section subject = section("subject");
  c.subject.id = subject.String("id", c.subject.id);
  c.subject.mass_kg = subject.Number("mass_kg", c.subject.mass_kg);
  c.subject.leg_length_m = subject.Number("leg_length_m", c.subject.leg_length_m);
  subject.RejectUnknown();

  Section terrain = section("terrain");
  c.k_left_n_per_m = terrain.Stiffness("left_kn_per_m", c.k_left_n_per_m);
  c.k_right_n_per_m = terrain.Stiffness("right_kn_per_m", c.k_right_n_per_m);
  terrain.RejectUnknown();

  Section walking = section("walking");
  c.speed_m_per_s = walking.Number("speed_m_per_s", c.speed_m_per_s);
  c.walking.speed_m_per_s = c.speed_m_per_s;
  // A knee angle key: absent keeps the field as it is (the default's exact bits).
  auto knee_angle = [&](const char* key, double* field_rad) {
    if (!walking.Node(key)) return;
    const double knee_deg = walking.Number(key, 0.0);
    if (!(knee_deg >= 0.0 && u::DegToRad(knee_deg) <= 1.2))
      throw InputError(At(file, *walking.Node(key)) + ": walking." + key + " = " +
                       datasets::CompactNumber(knee_deg) + ": expected 0 to 68.75 (1.2 rad)");
    *field_rad = u::DegToRad(knee_deg);
  };
  knee_angle("pre_swing_knee_deg", &c.walking.pre_swing_knee_rad);
  knee_angle("terminal_swing_knee_deg", &c.walking.terminal_swing_knee_rad);  // absent: off
  {
    const double kp = walking.Number("pre_swing_knee_nm_per_rad", c.walking.pre_swing_knee_kp);
    if (!(kp > 0.0 && kp <= 600.0))
      throw InputError(At(file, *walking.Node("pre_swing_knee_nm_per_rad")) +
                       ": walking.pre_swing_knee_nm_per_rad = " + datasets::CompactNumber(kp) +
                       ": expected above 0, at most 600");
    c.walking.pre_swing_knee_kp = kp;
  }
  {
    const std::string lanes = walking.String("lanes", "free");
    if (lanes == "own-belt") {
      c.walking = WithOwnBeltLanes(c.walking);
    } else if (lanes != "free") {
      throw InputError(At(file, *walking.Node("lanes")) + ": walking.lanes = \"" + lanes +
                       "\": expected \"free\" or \"own-belt\"");
    }
    if (walking.Node("toe_out_deg")) {
      const double deg = walking.Number("toe_out_deg", 0.0);
      if (!(deg >= 0.0 && u::DegToRad(deg) <= kMaxToeOutRad))
        throw InputError(At(file, *walking.Node("toe_out_deg")) + ": walking.toe_out_deg = " +
                         datasets::CompactNumber(deg) + ": expected 0 to 20");
      c.walking.toe_out_rad = u::DegToRad(deg);
    }
  }
  walking.RejectUnknown();

  Section controller = section("controller");
  const std::string kind = controller.String("kind", "tibia");
  if (kind == "tibia") {
    c.controller = datasets::ControllerKind::kTibia;
  } else if (kind == "admittance") {
    c.controller = datasets::ControllerKind::kAdmittance;
  } else {
    throw InputError(At(file, *controller.Node("kind")) + ": controller.kind = \"" + kind +
                     "\": expected \"tibia\" or \"admittance\"");
  }
  c.k_d_nm_per_rad = u::NmPerDegToNmPerRad(
      controller.Number("k_d_nm_per_deg", u::NmPerRadToNmPerDeg(c.k_d_nm_per_rad)));
  c.feedback_gain_k = controller.Number("feedback_gain_k", c.feedback_gain_k);
  c.b_d_nms_per_rad = u::NmsPerDegToNmsPerRad(
      controller.Number("b_d_nms_per_deg", u::NmsPerRadToNmsPerDeg(c.b_d_nms_per_rad)));
  c.equilibrium_offset_rad = u::DegToRad(
      controller.Number("equilibrium_offset_deg", u::RadToDeg(c.equilibrium_offset_rad)));
  const std::string reference = controller.String("gait_reference", "walker");
  if (reference == "walker") {
    c.calibration.reference = GaitReference::kWalkerStance;
  } else if (reference == "healthy") {
    c.calibration.reference = GaitReference::kHealthyPhaseMapped;
  } else {
    throw InputError(At(file, *controller.Node("gait_reference")) + ": controller.gait_reference = \"" +
                     reference + "\": expected \"walker\" or \"healthy\"");
  }
  const std::string image = controller.String("parameter_image", "");
  controller.RejectUnknown();
  if (!image.empty()) {
    std::filesystem::path p(image);
    if (p.is_relative()) p = path.parent_path() / p;
    c.parameter_image = ReadParameterImage(p);
    c.parameter_image_path = p.string();
  }

  Section trial = section("trial");
  c.strides = static_cast<int>(trial.Integer("strides", c.strides));
  const long long seed = trial.Integer("seed", static_cast<long long>(c.seed));
  if (seed < 0) throw InputError(file + ": trial.seed = " + std::to_string(seed) +
                                 ": expected a non-negative integer");
  c.seed = static_cast<std::uint64_t>(seed);
  c.warmup_strides = static_cast<int>(trial.Integer("warmup_strides", c.warmup_strides));
  trial.RejectUnknown();

  Section model = section("model");
  c.harness_damping_n_s_per_m =
      model.Number("harness_damping_n_s_per_m", c.harness_damping_n_s_per_m);
  c.harness_centering_n_per_m =
      model.Number("harness_centering_n_per_m", c.harness_centering_n_per_m);
  c.harness_ap_damping_n_s_per_m =
      model.Number("harness_ap_damping_n_s_per_m", c.harness_ap_damping_n_s_per_m);
  c.belt_damping_n_s_per_m = model.Number("belt_damping_n_s_per_m", c.belt_damping_n_s_per_m);
  c.belt_mass_kg = model.Number("belt_mass_kg", c.belt_mass_kg);
  c.device.motor_bandwidth_hz = model.Number("motor_bandwidth_hz", c.device.motor_bandwidth_hz);
  c.device.controller_rate_hz = model.Number("controller_rate_hz", c.device.controller_rate_hz);
  c.walking.noise_scale = model.Number("noise_scale", c.walking.noise_scale);
  model.RejectUnknown();

  std::string error;
  if (!c.Validate(&error)) throw InputError(file + ": " + error);
  return c;
}

}  // namespace ankletune::sim
