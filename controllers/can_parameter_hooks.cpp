// CAN receiver hooks for a ParameterBlock image (see can_parameter_hooks.h).
#include "controllers/can_parameter_hooks.h"

#include <cstring>

namespace ankletune::controllers {
namespace {

uint32_t Verdict(ParameterFault fault) {
  if (fault == ParameterFault::kNone) return 0;
  return static_cast<uint32_t>(CanAbortCode::kValidationBase) + static_cast<uint8_t>(fault);
}

}  // namespace

uint32_t ParameterImageVerdict(const uint8_t* image, uint32_t size) {
  if (size != sizeof(ParameterBlock)) {
    return static_cast<uint32_t>(CanAbortCode::kLengthMismatch);
  }
  // Aligned copy (slot bytes carry no alignment promise); static to keep
  // 12 KiB off the stack, and local so that a firmware which never calls
  // this (the hooks check in the controller's pending buffer) links none.
  static ParameterBlock block;
  std::memcpy(&block, image, sizeof block);
  return Verdict(ValidateParameterBlock(block));
}

uint32_t CanParameterHooks::ValidateImage(const uint8_t* image, uint32_t size) {
  // Without a controller nothing could apply it: refused like a bad block.
  if (controller_ == nullptr) return Verdict(ParameterFault::kBadMagic);
  if (size != sizeof(ParameterBlock)) {
    return static_cast<uint32_t>(CanAbortCode::kLengthMismatch);
  }
  return Verdict(controller_->CheckParameterImage(image, size));
}

bool CanParameterHooks::IsSafeInstant() {
  return controller_ != nullptr && controller_->IsSafeInstant();
}

void CanParameterHooks::ApplyImage(const uint8_t* image, uint32_t size) {
  if (controller_ == nullptr || size != sizeof(ParameterBlock)) return;
  // The set already running (a boot install after Init): no swap, so the
  // pending buffer stays free for checking the next image.
  if (std::memcmp(&controller_->active_parameters(), image, size) == 0) {
    last_swap_result_ = ParameterFault::kNone;
    return;
  }
  last_swap_result_ = controller_->RequestParameterSwap(image, size);
}

}  // namespace ankletune::controllers
