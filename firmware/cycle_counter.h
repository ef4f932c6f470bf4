// Instruction counting on QEMU. QEMU 7.2 does not model the DWT cycle
// counter (DWT_CYCCNT reads as zero) and Debian ships no TCG plugins, so the
// count comes from SysTick under `-icount shift=S`: QEMU then advances its
// virtual clock by exactly 2^S ns per executed guest instruction, and the
// SysTick (processor clock source, 25 MHz on mps2-an500, i.e. 40 ns a tick)
// counts that virtual time. One instruction is 2^S / 40 ticks (S = 7: 3.2
// ticks); the harness calibrates the factor with a loop of known length
// (step_cost_main.cpp) rather than trusting it.
#ifndef ANKLETUNE_FIRMWARE_CYCLE_COUNTER_H_
#define ANKLETUNE_FIRMWARE_CYCLE_COUNTER_H_

#include <cstdint>

namespace ankletune::firmware {

// Starts SysTick free-running from its 24-bit maximum, no interrupt.
void StartTickCounter();
// Current down-counter value (24 bits).
uint32_t ReadTicks();
// Ticks elapsed from `start` to `end` (two ReadTicks(), < 2^24 apart).
inline uint32_t TicksBetween(uint32_t start, uint32_t end) {
  return (start - end) & 0x00FFFFFFu;
}

}  // namespace ankletune::firmware

#endif  // ANKLETUNE_FIRMWARE_CYCLE_COUNTER_H_
