// Stack high-water mark by painting: at reset every word of the main stack
// below the reset handler's frame is set to a pattern; the deepest word no
// longer holding it marks the worst stack depth the program reached. This
// measures what -fstack-usage (per function, static) cannot: the real call
// chain, including newlib and the FPU context.
#ifndef ANKLETUNE_FIRMWARE_STACK_PAINT_H_
#define ANKLETUNE_FIRMWARE_STACK_PAINT_H_

#include <cstdint>

namespace ankletune::firmware {

inline constexpr uint32_t kStackPaint = 0x5AC3A55Cu;

// Paints [__stack_limit__, current sp - margin). Called by the reset handler.
void PaintStack();
// Bytes of the stack used so far (from its top to the deepest unpainted word).
uint32_t StackHighWaterBytes();
// Bytes the stack region holds.
uint32_t StackSizeBytes();

}  // namespace ankletune::firmware

#endif  // ANKLETUNE_FIRMWARE_STACK_PAINT_H_
