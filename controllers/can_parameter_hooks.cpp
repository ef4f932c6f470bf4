// CAN receiver hooks for a ParameterBlock image (see can_parameter_hooks.h).
#include "controllers/can_parameter_hooks.h"

#include <cstring>

namespace ankletune::controllers {
namespace {

// Aligned copy of an image (the slot bytes carry no alignment promise).
// Static, and one for both uses (never live at once): keeps 12 KiB off the
// device stack and another 12 KiB out of its RAM.
ParameterBlock g_scratch_block;

}  // namespace

uint32_t ParameterImageVerdict(const uint8_t* image, uint32_t size) {
  if (size != sizeof(ParameterBlock)) {
    return static_cast<uint32_t>(CanAbortCode::kLengthMismatch);
  }
  ParameterBlock& block = g_scratch_block;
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
  ParameterBlock& block = g_scratch_block;
  std::memcpy(&block, image, sizeof block);
  last_swap_result_ = controller_->RequestParameterSwap(block);
}

}  // namespace ankletune::controllers
