// CAN receiver hooks for a ParameterBlock image (see can_parameter_hooks.h).
#include "controllers/can_parameter_hooks.h"

#include <cstring>

namespace ankletune::controllers {

uint32_t ParameterImageVerdict(const uint8_t* image, uint32_t size) {
  if (size != sizeof(ParameterBlock)) {
    return static_cast<uint32_t>(CanAbortCode::kLengthMismatch);
  }
  // Copy into an aligned object: the slot bytes carry no alignment promise.
  static ParameterBlock block;  // static: keeps 12 KiB off the device stack
  std::memcpy(&block, image, sizeof block);
  const ParameterFault fault = ValidateParameterBlock(block);
  if (fault == ParameterFault::kNone) return 0;
  return static_cast<uint32_t>(CanAbortCode::kValidationBase) + static_cast<uint8_t>(fault);
}

uint32_t CanParameterHooks::ValidateImage(const uint8_t* image, uint32_t size) {
  return ParameterImageVerdict(image, size);
}

bool CanParameterHooks::IsSafeInstant() {
  return controller_ != nullptr && controller_->IsSafeInstant();
}

void CanParameterHooks::ApplyImage(const uint8_t* image, uint32_t size) {
  if (controller_ == nullptr || size != sizeof(ParameterBlock)) return;
  static ParameterBlock block;
  std::memcpy(&block, image, sizeof block);
  last_swap_result_ = controller_->RequestParameterSwap(block);
}

}  // namespace ankletune::controllers
