// SimulationConfig validation and the parameter block it implies.
#include "sim/simulation_config.h"

#include <cmath>
#include <sstream>

#include "controllers/safety.h"
#include "datasets/units.h"

namespace ankletune::sim {
namespace {

std::string Str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

}  // namespace

bool SimulationConfig::Validate(std::string* error) const {
  auto fail = [error](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  namespace u = datasets::units;
  if (!(subject.mass_kg >= 30.0 && subject.mass_kg <= 150.0))
    return fail("subject.mass_kg = " + Str(subject.mass_kg) + ": expected 30 to 150 kg");
  if (!(subject.leg_length_m >= 0.6 && subject.leg_length_m <= 1.2))
    return fail("subject.leg_length_m = " + Str(subject.leg_length_m) +
                ": expected 0.6 to 1.2 m");
  for (const auto& [name, k] : {std::pair<const char*, double>{"terrain.left_kn_per_m", k_left_n_per_m},
                                {"terrain.right_kn_per_m", k_right_n_per_m}}) {
    if (std::isnan(k) || k <= 0.0)
      return fail(std::string(name) + " = " + Str(u::NPerMToKnPerM(k)) +
                  ": expected a positive stiffness in kN/m or \"rigid\"");
    if (std::isfinite(k) && (k < 5000.0 || k > 1.0e7))
      return fail(std::string(name) + " = " + Str(u::NPerMToKnPerM(k)) +
                  ": expected 5 to 10000 kN/m (softer ground than 5 kN/m swallows the foot)");
  }
  if (!(belt_mass_kg >= 1.0 && belt_mass_kg <= 200.0))
    return fail("model.belt_mass_kg = " + Str(belt_mass_kg) + ": expected 1 to 200 kg");
  if (!(belt_damping_n_s_per_m >= 0.0 && belt_damping_n_s_per_m <= 1.0e5))
    return fail("model.belt_damping_n_s_per_m = " + Str(belt_damping_n_s_per_m) +
                ": expected 0 to 1e5");
  if (!(harness_damping_n_s_per_m >= 0.0 && harness_damping_n_s_per_m <= 2000.0))
    return fail("model.harness_damping_n_s_per_m = " + Str(harness_damping_n_s_per_m) +
                ": expected 0 to 2000");
  if (!(harness_centering_n_per_m >= 0.0 && harness_centering_n_per_m <= 1000.0))
    return fail("model.harness_centering_n_per_m = " + Str(harness_centering_n_per_m) +
                ": expected 0 to 1000");
  if (!(harness_ap_damping_n_s_per_m >= 0.0 && harness_ap_damping_n_s_per_m <= 500.0))
    return fail("model.harness_ap_damping_n_s_per_m = " + Str(harness_ap_damping_n_s_per_m) +
                ": expected 0 to 500");
  if (!(speed_m_per_s >= 0.4 && speed_m_per_s <= 1.0))
    return fail("walking.speed_m_per_s = " + Str(speed_m_per_s) +
                ": expected 0.4 to 1.0 m/s (the walker's tuned range)");
  if (controller != datasets::ControllerKind::kTibia &&
      controller != datasets::ControllerKind::kAdmittance)
    return fail("controller.kind: expected \"tibia\" or \"admittance\"");
  const double kd_min = static_cast<double>(controllers::kKdMinNmPerRad);
  const double kd_max = static_cast<double>(controllers::kKdMaxNmPerRad);
  const double k_min = static_cast<double>(controllers::kFeedbackGainMin);
  const double k_max = static_cast<double>(controllers::kFeedbackGainMax);
  const double bd_max = static_cast<double>(controllers::kDampingMaxNmsPerRad);
  if (!(k_d_nm_per_rad >= kd_min && k_d_nm_per_rad <= kd_max))
    return fail("controller.k_d_nm_per_deg = " + Str(u::NmPerRadToNmPerDeg(k_d_nm_per_rad)) +
                ": outside the device range " +
                Str(u::NmPerRadToNmPerDeg(kd_min)) + " to " + Str(u::NmPerRadToNmPerDeg(kd_max)) +
                " N·m/deg");
  if (!(feedback_gain_k >= k_min && feedback_gain_k <= k_max))
    return fail("controller.feedback_gain_k = " + Str(feedback_gain_k) +
                ": outside the device range " + Str(k_min) + " to " + Str(k_max) + " mm/deg");
  if (!(b_d_nms_per_rad >= 0.0 && b_d_nms_per_rad <= bd_max))
    return fail("controller.b_d_nms_per_deg = " + Str(u::NmsPerRadToNmsPerDeg(b_d_nms_per_rad)) +
                ": outside the device range 0 to " +
                Str(u::NmsPerRadToNmsPerDeg(bd_max)) + " N·m·s/deg");
  if (!(std::abs(equilibrium_offset_rad) <= u::DegToRad(10.0)))
    return fail("controller.equilibrium_offset_deg = " + Str(u::RadToDeg(equilibrium_offset_rad)) +
                ": expected -10 to 10 deg");
  if (strides < 1 || strides > 2000)
    return fail("trial.strides = " + std::to_string(strides) + ": expected 1 to 2000");
  if (warmup_strides < 0 || warmup_strides > 50)
    return fail("trial.warmup_strides = " + std::to_string(warmup_strides) +
                ": expected 0 to 50");
  std::string sub;
  if (!walking.IsValid(&sub)) return fail("walking: " + sub);
  if (!device.IsValid(&sub)) return fail("model: " + sub);
  if (parameter_image &&
      controllers::ValidateParameterBlock(MakeParameterBlock()) != controllers::ParameterFault::kNone)
    return fail("controller.parameter_image: the block with this K_d, K, B_d fails validation");
  return true;
}

controllers::ParameterBlock SimulationConfig::MakeParameterBlock() const {
  controllers::ParameterBlock block =
      parameter_image ? *parameter_image : controllers::MakeDefaultParameterBlock();
  if (!parameter_image) ApplySubjectCalibration(calibration, &block);
  block.admittance.k_d_nm_per_rad = static_cast<float>(k_d_nm_per_rad);
  block.admittance.feedback_gain_k = static_cast<float>(feedback_gain_k);
  block.admittance.b_d_nms_per_rad = static_cast<float>(b_d_nms_per_rad);
  if (equilibrium_offset_rad != 0.0)
    controllers::ShiftGaitReference(&block, static_cast<float>(equilibrium_offset_rad));
  block.tibia.leg_length_m = static_cast<float>(subject.leg_length_m);
  controllers::SealParameterBlock(&block);
  return block;
}

}  // namespace ankletune::sim
