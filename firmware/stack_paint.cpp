// Stack painting (see stack_paint.h).
#include "firmware/stack_paint.h"

extern "C" {
extern uint32_t __stack_limit__;
extern uint32_t __stack_top__;
}

namespace ankletune::firmware {

void PaintStack() {
  uint32_t sp;
  asm volatile("mov %0, sp" : "=r"(sp));
  // Leave this function's own frame (and a few words below it) alone.
  volatile uint32_t* const end = reinterpret_cast<uint32_t*>(sp - 64);
  for (volatile uint32_t* p = &__stack_limit__; p < end; ++p) *p = kStackPaint;
}

uint32_t StackHighWaterBytes() {
  const volatile uint32_t* p = &__stack_limit__;
  while (p < &__stack_top__ && *p == kStackPaint) ++p;
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&__stack_top__) -
                               reinterpret_cast<uintptr_t>(p));
}

uint32_t StackSizeBytes() {
  return static_cast<uint32_t>(reinterpret_cast<uintptr_t>(&__stack_top__) -
                               reinterpret_cast<uintptr_t>(&__stack_limit__));
}

}  // namespace ankletune::firmware
