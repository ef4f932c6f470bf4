// The top-level embedded controller the device (and sim/, tuning/) runs once
// per control period: it estimates the ankle moment from the series spring,
// M = LUT1(x, q) (the paper's eq. (1)), runs the tibia controller (TC,
// eqs. (1)-(4)) and, in admittance mode, the admittance controller (AC,
// eqs. (5)-(11)) on top of it, then limits the motor command.
//
// Safety behaviour, every step:
//   - the sensor sample is checked (safety.h). A NaN/Inf or out-of-range
//     value, or a bad period, sets its fault bit (latched until
//     ClearFaults()) and the output holds the last good motor command; no
//     output field is ever NaN.
//   - once any fault is latched and the sensors are good again, admittance
//     mode falls back to the TC (the device's default controller) until
//     ClearFaults().
//   - the motor command is clamped to the travel and rate limits; clamping
//     is reported in limit_flags, not as a fault.
// Parameter swap (double buffer): RequestParameterSwap() validates the
// candidate at once; a refused block leaves the active one in place and
// latches kParameterRejected. An accepted one is copied into the pending
// buffer and applied whole at the start of the first Step() taken at a safe
// instant (swing phase or standstill, with |M| below the swap limit); the
// TC/AC states carry over so the command stays continuous.
//
// Step() never allocates, raises exceptions, locks or loops unboundedly; the same
// sequence of inputs after Init() gives bitwise the same outputs. There are
// no locks: call RequestParameterSwap(), SetMode() and ClearFaults() from the
// control context between two Step() calls (the CAN receiver does), never
// concurrently with Step().
#ifndef ANKLETUNE_CONTROLLERS_PROSTHESIS_CONTROLLER_H_
#define ANKLETUNE_CONTROLLERS_PROSTHESIS_CONTROLLER_H_

#include <cstdint>

#include "controllers/admittance_controller.h"
#include "controllers/lut.h"
#include "controllers/parameter_block.h"
#include "controllers/safety.h"
#include "controllers/tibia_controller.h"

namespace ankletune::controllers {

struct SensorSample {
  float ankle_angle_rad;       // dorsiflexion positive
  float motor_position_m;      // ball-screw position
  float tibia_gyro_rad_per_s;  // sagittal tibia angular velocity
};

enum class ControllerMode : uint8_t { kTibia = 0, kAdmittance = 1 };

struct ControlOutput {
  float motor_position_command_m;  // to the low-level motor position loop
  float ankle_moment_nm;           // LUT1(x, q), plantarflexion positive
  float desired_angle_rad;         // q_d (AC) or the TC reference angle q_g
  float gait_percent;
  uint32_t faults;                 // bit mask of FaultBit(Fault::...) (latched)
  uint8_t limit_flags;             // bit mask of LimitBit(LimitFlag::...)
};

struct ProsthesisControllerState {
  TibiaState tibia;
  AdmittanceState admittance;
  ControlOutput last_output;
  float last_good_command_m = 0.0f;
  float last_good_moment_nm = 0.0f;
  uint32_t latched_faults = 0;
  uint32_t step_count = 0;
  uint32_t swaps_applied = 0;
  ControllerMode mode = ControllerMode::kTibia;
  ControllerMode effective_mode = ControllerMode::kTibia;  // after fallback
  uint8_t initialised = 0;
  uint8_t swap_pending = 0;
  uint8_t safe_instant = 0;
  uint8_t have_command = 0;  // last_good_command_m holds a real command
  ParameterFault last_swap_result = ParameterFault::kNone;
};

class ProsthesisController {
 public:
  // The only place that may do setup work. `params` should already be
  // validated; if ValidateParameterBlock() refuses it the controller keeps
  // MakeDefaultParameterBlock() and latches kParameterRejected.
  // Returns the validation result.
  ParameterFault Init(const ParameterBlock& params, ControllerMode mode);
  // The same from a block held as bytes (kBadMagic if size is not
  // sizeof(ParameterBlock)), copied straight into the active buffer.
  ParameterFault Init(const uint8_t* image, uint32_t size, ControllerMode mode);

  ControlOutput Step(const SensorSample& in, float period_s);

  // Validated now; applied whole at the next safe instant. Returns kNone if
  // the controller is at a safe instant now (applied at the next Step()),
  // kNotSafeInstant if accepted and waiting, or the reason it was refused.
  ParameterFault RequestParameterSwap(const ParameterBlock& candidate);
  // The same for a block held as bytes (a CAN receiver slot in flash, no
  // alignment promise): copied straight into the pending buffer, so no
  // second 12 KiB block is needed. kBadMagic if size is not
  // sizeof(ParameterBlock). A refused image also cancels a swap waiting.
  ParameterFault RequestParameterSwap(const uint8_t* image, uint32_t size);
  // ValidateParameterBlock() of a block held as bytes, using the pending
  // buffer as its aligned copy. While a swap waits in that buffer it is not
  // touched and the answer is kNotSafeInstant (ask again after the swap).
  ParameterFault CheckParameterImage(const uint8_t* image, uint32_t size);

  // Swing phase or standstill, with |M| below limits.swap_moment_max_nm,
  // as of the last Step().
  bool IsSafeInstant() const { return state_.safe_instant != 0; }

  void SetMode(ControllerMode mode) { state_.mode = mode; }
  // Clears the latched faults (the operator acknowledged them).
  void ClearFaults() { state_.latched_faults = 0; }

  const ProsthesisControllerState& state() const { return state_; }
  const ParameterBlock& active_parameters() const { return buffers_[active_]; }
  bool swap_pending() const { return state_.swap_pending != 0; }

 private:
  void ApplyPendingIfSafe();
  // Init() after buffers_[0] holds the candidate whose verdict is `fault`.
  ParameterFault FinishInit(ParameterFault fault, ControllerMode mode);

  ParameterBlock buffers_[2];  // active and pending
  uint8_t active_ = 0;
  TibiaController tibia_;
  AdmittanceController admittance_;
  ProsthesisControllerState state_;
};

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_PROSTHESIS_CONTROLLER_H_
