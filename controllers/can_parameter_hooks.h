// Binds the CAN receiver (can_receiver.h) to the prosthesis controller: an
// image is a ParameterBlock byte for byte, validated by the same
// ValidateParameterBlock() the controller runs, and a commit goes through
// ProsthesisController::RequestParameterSwap() only when
// ProsthesisController::IsSafeInstant() says the foot is in swing or at
// standstill.
//
// Refusals map to abort codes: wrong size -> kLengthMismatch, a validator
// fault f -> kValidationBase + f (so the host can print its name). The
// image is checked in the controller's pending buffer
// (ProsthesisController::CheckParameterImage), so while a committed set
// waits there for its safe instant another image is refused with
// kValidationBase + kNotSafeInstant.
#ifndef ANKLETUNE_CONTROLLERS_CAN_PARAMETER_HOOKS_H_
#define ANKLETUNE_CONTROLLERS_CAN_PARAMETER_HOOKS_H_

#include <cstdint>

#include "controllers/can_receiver.h"
#include "controllers/parameter_block.h"
#include "controllers/prosthesis_controller.h"

namespace ankletune::controllers {

static_assert(sizeof(ParameterBlock) <= kCanSlotCapacityBytes,
              "a parameter block must fit a CAN receiver slot");

// The abort code a parameter-block image gets from the device validator
// (0 when valid).
uint32_t ParameterImageVerdict(const uint8_t* image, uint32_t size);

class CanParameterHooks final : public CanDeviceHooks {
 public:
  explicit CanParameterHooks(ProsthesisController* controller) : controller_(controller) {}

  uint32_t ValidateImage(const uint8_t* image, uint32_t size) override;
  bool IsSafeInstant() override;
  void ApplyImage(const uint8_t* image, uint32_t size) override;

  // Result of the last RequestParameterSwap() (kNone or kNotSafeInstant when
  // accepted).
  ParameterFault last_swap_result() const { return last_swap_result_; }

 private:
  ProsthesisController* controller_;
  ParameterFault last_swap_result_ = ParameterFault::kNone;
};

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_CAN_PARAMETER_HOOKS_H_
