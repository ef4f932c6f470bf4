// Golden-trajectory scenarios and comparison (see golden_trajectory.h).
#include "tests/firmware/golden_trajectory.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "controllers/prosthesis_controller.h"
#include "tests/controllers/sea_plant.h"

namespace ankletune::firmware::host {
namespace c = ankletune::controllers;
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRateHz = 1000.0;
constexpr double kStridePeriodS = 1.47;
constexpr double kStanceFraction = 0.6;
constexpr double kPeakMomentNm = 1.2 * 59.0;
constexpr double kStandstillS = 0.6;  // quiet start: standstill is a safe instant

// A sensor fault or an event at a fraction of the trial.
enum class Inject { kNone, kGyroNan, kGyroInf, kGyroHigh, kAngleNan, kAngleBeyondLut,
                    kMotorOutOfRange, kBadPeriod };

struct Scheduled {
  double at;  // fraction of the trial
  Inject inject;
  uint32_t events;
  int length;  // samples
};

// Fault cases along the trial (fractions of the step count).
constexpr Scheduled kSchedule[] = {
    {0.30, Inject::kGyroNan, 0, 1},
    {0.32, Inject::kNone, kGoldenEventClearFaults, 1},
    {0.43, Inject::kAngleNan, 0, 1},
    {0.45, Inject::kNone, kGoldenEventClearFaults, 1},
    {0.53, Inject::kAngleBeyondLut, 0, 30},
    {0.60, Inject::kNone, kGoldenEventModeTibia, 1},
    {0.62, Inject::kNone, kGoldenEventModeAdmittance, 1},
    {0.66, Inject::kMotorOutOfRange, 0, 1},
    {0.68, Inject::kNone, kGoldenEventClearFaults, 1},
    {0.76, Inject::kBadPeriod, 0, 1},
    {0.78, Inject::kNone, kGoldenEventClearFaults, 1},
    {0.83, Inject::kGyroInf, 0, 1},
    {0.85, Inject::kNone, kGoldenEventClearFaults, 1},
    {0.90, Inject::kGyroHigh, 0, 3},  // left latched to the end
};

c::ParameterBlock ScenarioBlock(c::Interpolation interp, double k_d_nm_per_deg,
                                double b_d_nms_per_rad) {
  c::ParameterBlock p = c::MakeDefaultParameterBlock();
  p.interpolation = static_cast<uint8_t>(interp);
  p.admittance.k_d_nm_per_rad = static_cast<float>(k_d_nm_per_deg * 180.0 / kPi);
  p.admittance.b_d_nms_per_rad = static_cast<float>(b_d_nms_per_rad);
  if (b_d_nms_per_rad > 0.0) {
    // Tight travel and speed: the limiter engages in stance and push-off.
    p.limits.motor_position_max_m = 0.006f;
    p.limits.motor_speed_max_m_per_s = 0.06f;
  }
  c::SealParameterBlock(&p);
  if (c::ValidateParameterBlock(p) != c::ParameterFault::kNone) {
    throw std::logic_error("golden scenario block does not validate");
  }
  return p;
}

}  // namespace

// Closed-loop walking trial; the controller sees the (faulted) samples, the
// plant the commands.
std::vector<GoldenInput> RecordWalkingTrial(const c::ParameterBlock& block, c::ControllerMode mode,
                                            double tibia_amplitude_rad, int steps,
                                            bool inject_faults) {
  c::host::SeaPlant plant{c::host::SeaPlantConfig{}};
  plant.Reset(0.0);
  c::ProsthesisController ctl;
  ctl.Init(block, mode);
  const double h = 1.0 / kRateHz;
  const double omega = 2.0 * kPi / kStridePeriodS;
  const double stance_s = kStanceFraction * kStridePeriodS;
  std::vector<GoldenInput> inputs;
  inputs.reserve(static_cast<size_t>(steps));
  for (int i = 0; i < steps; ++i) {
    const double t = i * h;
    const double walk_t = t - kStandstillS;
    const bool walking = walk_t >= 0.0;
    const double gyro = walking ? tibia_amplitude_rad * omega * std::sin(omega * walk_t) : 0.0;
    const double m_ext =
        walking ? c::host::StanceMomentProfile(std::fmod(walk_t, kStridePeriodS), stance_s,
                                               kPeakMomentNm)
                : 0.0;
    GoldenInput in{};
    in.time_s = static_cast<float>(t);
    in.ankle_angle_rad = static_cast<float>(plant.ankle_angle_rad());
    in.motor_position_m = static_cast<float>(plant.motor_position_m());
    in.tibia_gyro_rad_per_s = static_cast<float>(gyro);
    in.period_s = static_cast<float>(h);
    for (const Scheduled& s : kSchedule) {
      if (!inject_faults) break;
      const int at = static_cast<int>(s.at * steps);
      if (i < at || i >= at + s.length) continue;
      in.events |= (i == at) ? s.events : 0u;
      switch (s.inject) {
        case Inject::kNone: break;
        case Inject::kGyroNan: in.tibia_gyro_rad_per_s = std::numeric_limits<float>::quiet_NaN(); break;
        case Inject::kGyroInf: in.tibia_gyro_rad_per_s = std::numeric_limits<float>::infinity(); break;
        case Inject::kGyroHigh: in.tibia_gyro_rad_per_s = 20.0f; break;
        case Inject::kAngleNan: in.ankle_angle_rad = std::numeric_limits<float>::quiet_NaN(); break;
        case Inject::kAngleBeyondLut: in.ankle_angle_rad = 0.30543262f; break;  // 17.5 deg
        case Inject::kMotorOutOfRange: in.motor_position_m = 0.035f; break;
        case Inject::kBadPeriod: in.period_s = 0.2f; break;
      }
    }
    ApplyGoldenEvents(&ctl, in.events);
    const c::ControlOutput out = ctl.Step(
        c::SensorSample{in.ankle_angle_rad, in.motor_position_m, in.tibia_gyro_rad_per_s},
        in.period_s);
    plant.Advance(h, out.motor_position_command_m, m_ext);
    inputs.push_back(in);
  }
  return inputs;
}

namespace {

void Append(std::string* out, const void* p, size_t n) {
  out->append(static_cast<const char*>(p), n);
}

std::string Hex(float v) {
  uint32_t u;
  std::memcpy(&u, &v, 4);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.9g (0x%08x)", static_cast<double>(v), u);
  return buf;
}

}  // namespace

std::vector<GoldenScenario> MakeGoldenScenarios(int steps) {
  std::vector<GoldenScenario> scenarios;
  for (c::Interpolation interp : {c::Interpolation::kLinear, c::Interpolation::kCubic}) {
    for (double k_d : {10.0, 20.0}) {
      for (double b_d : {0.0, 3.0}) {
        for (c::ControllerMode mode : {c::ControllerMode::kTibia, c::ControllerMode::kAdmittance}) {
          GoldenScenario s;
          char name[64];
          std::snprintf(name, sizeof name, "%s_%s_kd%g_bd%g",
                        mode == c::ControllerMode::kTibia ? "tc" : "ac",
                        interp == c::Interpolation::kCubic ? "cubic" : "bilinear", k_d, b_d);
          s.name = name;
          s.block = ScenarioBlock(interp, k_d, b_d);
          s.mode = mode;
          // Every other trial with a shorter stride (L_n < 1): the TC then
          // blends in its moment feedback (eqs. (2)-(3)).
          const double amplitude = (scenarios.size() % 2 == 0) ? 0.2976 : 0.22;
          s.inputs = RecordWalkingTrial(s.block, mode, amplitude, steps, true);
          RunOnHost(&s);
          scenarios.push_back(std::move(s));
        }
      }
    }
  }
  return scenarios;
}

void RunOnHost(GoldenScenario* s) {
  c::ProsthesisController ctl;
  ctl.Init(s->block, s->mode);
  s->outputs.clear();
  for (const GoldenInput& in : s->inputs) {
    ApplyGoldenEvents(&ctl, in.events);
    const c::ControlOutput out = ctl.Step(
        c::SensorSample{in.ankle_angle_rad, in.motor_position_m, in.tibia_gyro_rad_per_s},
        in.period_s);
    s->outputs.push_back(MakeGoldenOutput(out, ctl.state()));
  }
}

std::string FormatGoldenInputs(const std::vector<GoldenScenario>& scenarios) {
  std::string out;
  const GoldenFileHeader h{kGoldenInputMagic, kGoldenVersion,
                           static_cast<uint32_t>(scenarios.size()), 0};
  Append(&out, &h, sizeof h);
  for (const GoldenScenario& s : scenarios) {
    GoldenScenarioHeader sh{};
    std::strncpy(sh.name, s.name.c_str(), sizeof sh.name - 1);
    sh.step_count = static_cast<uint32_t>(s.inputs.size());
    sh.mode = static_cast<uint8_t>(s.mode);
    Append(&out, &sh, sizeof sh);
    Append(&out, &s.block, sizeof s.block);
    Append(&out, s.inputs.data(), s.inputs.size() * sizeof(GoldenInput));
  }
  return out;
}

std::vector<GoldenScenario> ParseGoldenInputs(const std::string& bytes) {
  size_t at = 0;
  auto take = [&](void* p, size_t n) {
    if (bytes.size() - at < n) throw std::runtime_error("golden input file truncated");
    std::memcpy(p, bytes.data() + at, n);
    at += n;
  };
  GoldenFileHeader h{};
  take(&h, sizeof h);
  if (h.magic != kGoldenInputMagic || h.version != kGoldenVersion ||
      h.scenario_count > kGoldenMaxScenarios) {
    throw std::runtime_error("golden input file header: wrong magic, version or count");
  }
  std::vector<GoldenScenario> scenarios(h.scenario_count);
  for (GoldenScenario& s : scenarios) {
    GoldenScenarioHeader sh{};
    take(&sh, sizeof sh);
    sh.name[sizeof sh.name - 1] = '\0';
    if (sh.step_count > kGoldenMaxSteps || sh.mode > 1) {
      throw std::runtime_error(std::string("golden scenario ") + sh.name + ": bad header");
    }
    s.name = sh.name;
    s.mode = static_cast<c::ControllerMode>(sh.mode);
    take(&s.block, sizeof s.block);
    s.inputs.resize(sh.step_count);
    take(s.inputs.data(), s.inputs.size() * sizeof(GoldenInput));
  }
  if (at != bytes.size()) throw std::runtime_error("golden input file has trailing bytes");
  return scenarios;
}

std::string FormatGoldenOutputs(const std::vector<GoldenScenario>& scenarios) {
  std::string out;
  const GoldenFileHeader h{kGoldenOutputMagic, kGoldenVersion,
                           static_cast<uint32_t>(scenarios.size()), 0};
  Append(&out, &h, sizeof h);
  for (const GoldenScenario& s : scenarios) {
    Append(&out, s.outputs.data(), s.outputs.size() * sizeof(GoldenOutput));
  }
  return out;
}

std::vector<std::vector<GoldenOutput>> ParseGoldenOutputs(
    const std::string& bytes, const std::vector<GoldenScenario>& scenarios) {
  size_t expected = sizeof(GoldenFileHeader);
  for (const GoldenScenario& s : scenarios) expected += s.inputs.size() * sizeof(GoldenOutput);
  GoldenFileHeader h{};
  if (bytes.size() < sizeof h) throw std::runtime_error("output file shorter than its header");
  std::memcpy(&h, bytes.data(), sizeof h);
  if (h.magic != kGoldenOutputMagic || h.version != kGoldenVersion ||
      h.scenario_count != scenarios.size()) {
    throw std::runtime_error("output file header: wrong magic, version or scenario count");
  }
  if (bytes.size() != expected) {
    throw std::runtime_error("output file has " + std::to_string(bytes.size()) +
                             " bytes, expected " + std::to_string(expected));
  }
  std::vector<std::vector<GoldenOutput>> out;
  size_t at = sizeof h;
  for (const GoldenScenario& s : scenarios) {
    std::vector<GoldenOutput> v(s.inputs.size());
    std::memcpy(v.data(), bytes.data() + at, v.size() * sizeof(GoldenOutput));
    at += v.size() * sizeof(GoldenOutput);
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<std::string> CompareGoldenOutputs(const std::vector<GoldenScenario>& scenarios,
                                              const std::vector<std::vector<GoldenOutput>>& actual,
                                              size_t max_lines) {
  struct FloatField {
    const char* name;
    float GoldenOutput::*member;
  };
  static const FloatField kFloats[] = {
      {"motor_position_command_m", &GoldenOutput::motor_position_command_m},
      {"ankle_moment_nm", &GoldenOutput::ankle_moment_nm},
      {"desired_angle_rad", &GoldenOutput::desired_angle_rad},
      {"gait_percent", &GoldenOutput::gait_percent},
      {"admittance_offset_rad", &GoldenOutput::admittance_offset_rad},
      {"admittance_offset_rate_rad_per_s", &GoldenOutput::admittance_offset_rate_rad_per_s},
      {"equilibrium_angle_rad", &GoldenOutput::equilibrium_angle_rad},
      {"tibia_angle_rad", &GoldenOutput::tibia_angle_rad},
      {"tibia_gyro_bias_rad_per_s", &GoldenOutput::tibia_gyro_bias_rad_per_s},
      {"normalised_stride_length", &GoldenOutput::normalised_stride_length},
      {"last_good_command_m", &GoldenOutput::last_good_command_m},
  };
  std::vector<std::string> lines;
  size_t differences = 0;
  for (size_t k = 0; k < scenarios.size(); ++k) {
    const GoldenScenario& s = scenarios[k];
    for (size_t i = 0; i < s.outputs.size(); ++i) {
      const GoldenOutput& e = s.outputs[i];
      const GoldenOutput& a = actual[k][i];
      if (std::memcmp(&e, &a, sizeof e) == 0) continue;
      ++differences;
      if (lines.size() >= max_lines) continue;
      std::string line = s.name + " step " + std::to_string(i) + ":";
      for (const FloatField& f : kFloats) {
        if (std::memcmp(&(e.*f.member), &(a.*f.member), 4) != 0) {
          line += std::string(" ") + f.name + " host " + Hex(e.*f.member) + " firmware " +
                  Hex(a.*f.member) + ";";
        }
      }
      if (e.faults != a.faults || e.limit_flags != a.limit_flags ||
          e.effective_mode != a.effective_mode || e.safe_instant != a.safe_instant ||
          e.swap_pending != a.swap_pending) {
        line += " flags differ (faults " + std::to_string(e.faults) + "/" +
                std::to_string(a.faults) + ", limits " + std::to_string(e.limit_flags) + "/" +
                std::to_string(a.limit_flags) + ")";
      }
      lines.push_back(line);
    }
  }
  if (differences > lines.size()) {
    lines.push_back("... " + std::to_string(differences) + " differing steps in all");
  }
  return lines;
}

}  // namespace ankletune::firmware::host
