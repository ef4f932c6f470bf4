// Top-level embedded controller: sensing, TC/AC, safety, parameter swap.
#include "controllers/prosthesis_controller.h"

#include <cmath>
#include <cstring>

namespace ankletune::controllers {

ParameterFault ProsthesisController::Init(const ParameterBlock& params, ControllerMode mode) {
  const ParameterFault fault = ValidateParameterBlock(params);
  if (fault == ParameterFault::kNone) buffers_[0] = params;
  return FinishInit(fault, mode);
}

ParameterFault ProsthesisController::Init(const uint8_t* image, uint32_t size, ControllerMode mode) {
  ParameterFault fault = ParameterFault::kBadMagic;
  if (size == sizeof(ParameterBlock)) {
    std::memcpy(&buffers_[0], image, sizeof(ParameterBlock));
    fault = ValidateParameterBlock(buffers_[0]);
  }
  return FinishInit(fault, mode);
}

ParameterFault ProsthesisController::FinishInit(ParameterFault fault, ControllerMode mode) {
  state_ = ProsthesisControllerState{};
  if (fault != ParameterFault::kNone) {
    FillParameterBlockFromGeometry(SeaGeometry{}, &buffers_[0]);  // the defaults, in place
    state_.latched_faults |= FaultBit(Fault::kParameterRejected);
  }
  buffers_[1] = buffers_[0];
  active_ = 0;
  tibia_.Reset();
  admittance_.Reset();
  state_.mode = mode;
  state_.effective_mode = mode;
  state_.last_swap_result = fault;
  state_.initialised = 1;
  return fault;
}

ParameterFault ProsthesisController::RequestParameterSwap(const ParameterBlock& candidate) {
  const ParameterFault fault = ValidateParameterBlock(candidate);
  state_.last_swap_result = fault;
  if (fault != ParameterFault::kNone) {
    state_.latched_faults |= FaultBit(Fault::kParameterRejected);
    return fault;
  }
  buffers_[active_ ^ 1u] = candidate;
  state_.swap_pending = 1;
  if (!state_.initialised || IsSafeInstant()) return ParameterFault::kNone;
  return ParameterFault::kNotSafeInstant;
}

ParameterFault ProsthesisController::RequestParameterSwap(const uint8_t* image, uint32_t size) {
  ParameterFault fault = ParameterFault::kBadMagic;
  ParameterBlock& pending = buffers_[active_ ^ 1u];
  state_.swap_pending = 0;
  if (size == sizeof(ParameterBlock)) {
    std::memcpy(&pending, image, sizeof pending);
    fault = ValidateParameterBlock(pending);
  }
  state_.last_swap_result = fault;
  if (fault != ParameterFault::kNone) {
    state_.latched_faults |= FaultBit(Fault::kParameterRejected);
    return fault;
  }
  state_.swap_pending = 1;
  if (!state_.initialised || IsSafeInstant()) return ParameterFault::kNone;
  return ParameterFault::kNotSafeInstant;
}

ParameterFault ProsthesisController::CheckParameterImage(const uint8_t* image, uint32_t size) {
  if (state_.swap_pending) return ParameterFault::kNotSafeInstant;
  if (size != sizeof(ParameterBlock)) return ParameterFault::kBadMagic;
  ParameterBlock& scratch = buffers_[active_ ^ 1u];
  std::memcpy(&scratch, image, sizeof scratch);
  return ValidateParameterBlock(scratch);
}

void ProsthesisController::ApplyPendingIfSafe() {
  if (state_.swap_pending && state_.safe_instant) {
    active_ ^= 1u;
    state_.swap_pending = 0;
    ++state_.swaps_applied;
  }
}

ControlOutput ProsthesisController::Step(const SensorSample& in, float period_s) {
  ControlOutput out{};
  if (!state_.initialised) {
    // No parameters yet: echo the measured position (inside the hard
    // envelope), report it.
    out.faults = FaultBit(Fault::kNotInitialised);
    const float x = in.motor_position_m;
    const bool x_ok = std::isfinite(x) && x >= kHardMotorPositionMinM && x <= kHardMotorPositionMaxM;
    out.motor_position_command_m = x_ok ? x : 0.0f;
    return out;
  }
  ApplyPendingIfSafe();
  const ParameterBlock& p = buffers_[active_];
  const auto interp = static_cast<Interpolation>(p.interpolation);
  ++state_.step_count;

  const uint32_t sensor_faults = CheckSensors(p.limits, in.ankle_angle_rad, in.motor_position_m,
                                              in.tibia_gyro_rad_per_s, period_s);
  if (sensor_faults != 0) {
    // Hold: the last good command (or, before any, the measured position if
    // it is usable) and the last good estimates; nothing non-finite leaves.
    state_.latched_faults |= sensor_faults;
    if (!state_.have_command) {
      const bool x_ok = std::isfinite(in.motor_position_m) &&
                        in.motor_position_m >= p.limits.motor_position_min_m &&
                        in.motor_position_m <= p.limits.motor_position_max_m;
      state_.last_good_command_m = x_ok ? in.motor_position_m : 0.0f;
      state_.have_command = 1;
    }
    out.motor_position_command_m = state_.last_good_command_m;
    out.ankle_moment_nm = state_.last_good_moment_nm;
    out.desired_angle_rad = state_.last_output.desired_angle_rad;
    out.gait_percent = state_.last_output.gait_percent;
    out.faults = state_.latched_faults;
    state_.safe_instant = 0;
    state_.effective_mode = ControllerMode::kTibia;
    state_.last_output = out;
    return out;
  }
  if (!state_.have_command) {
    state_.last_good_command_m = in.motor_position_m;
    state_.have_command = 1;
  }

  uint8_t limit_flags = 0;
  // Eq. (1): the moment through the series spring.
  const LutResult m = Evaluate(p.lut1, in.motor_position_m, in.ankle_angle_rad, interp);
  if (m.out_of_range) limit_flags |= LimitBit(LimitFlag::kLutClamped);
  const float moment_nm = m.value;

  const TibiaTables tt{&p.gait_lut, &p.lut3, interp};
  const TibiaOutput tc = tibia_.Step(p.tibia, tt, in.tibia_gyro_rad_per_s, moment_nm, period_s);
  // The AC runs in both modes so that its state is warm on a mode change.
  const AdmittanceTables at{&p.lut2, &p.lut3, interp};
  const AdmittanceOutput ac = admittance_.Step(p.admittance, at, tc.motor_position_m, moment_nm,
                                               in.ankle_angle_rad, period_s);

  const bool fallback = (state_.latched_faults & kFallbackFaultMask) != 0;
  state_.effective_mode = fallback ? ControllerMode::kTibia : state_.mode;
  float command_m;
  float desired_rad;
  bool lut_clamped;
  if (state_.effective_mode == ControllerMode::kAdmittance) {
    command_m = ac.motor_position_m;
    desired_rad = ac.desired_angle_rad;
    lut_clamped = ac.lut_out_of_range || tc.lut_out_of_range;
  } else {
    command_m = tc.motor_position_m;
    desired_rad = tc.reference_angle_rad;
    lut_clamped = tc.lut_out_of_range;
  }
  if (lut_clamped) limit_flags |= LimitBit(LimitFlag::kLutClamped);
  if (!std::isfinite(command_m) || !std::isfinite(desired_rad) || !std::isfinite(moment_nm)) {
    state_.latched_faults |= FaultBit(Fault::kOutputNotFinite);
    command_m = state_.last_good_command_m;
    desired_rad = state_.last_output.desired_angle_rad;
  }
  command_m =
      LimitMotorCommand(p.limits, command_m, state_.last_good_command_m, period_s, &limit_flags);

  state_.last_good_command_m = command_m;
  if (std::isfinite(moment_nm)) state_.last_good_moment_nm = moment_nm;
  const bool unloaded = std::fabs(state_.last_good_moment_nm) < p.limits.swap_moment_max_nm;
  const bool quiet_phase = tibia_.state().in_swing || tibia_.state().standstill;
  state_.safe_instant = (unloaded && quiet_phase) ? 1 : 0;
  state_.tibia = tibia_.state();
  state_.admittance = admittance_.state();

  out.motor_position_command_m = command_m;
  out.ankle_moment_nm = state_.last_good_moment_nm;
  out.desired_angle_rad = desired_rad;
  out.gait_percent = tc.gait_percent;
  out.faults = state_.latched_faults;
  out.limit_flags = limit_flags;
  state_.last_output = out;
  return out;
}

}  // namespace ankletune::controllers
