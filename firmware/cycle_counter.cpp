// SysTick as a free-running tick counter (see cycle_counter.h).
#include "firmware/cycle_counter.h"

namespace ankletune::firmware {
namespace {

constexpr uintptr_t kSystCsr = 0xE000E010u;
constexpr uintptr_t kSystRvr = 0xE000E014u;
constexpr uintptr_t kSystCvr = 0xE000E018u;
constexpr uint32_t kCsrEnable = 1u << 0;
constexpr uint32_t kCsrProcessorClock = 1u << 2;

volatile uint32_t& Reg(uintptr_t address) { return *reinterpret_cast<volatile uint32_t*>(address); }

}  // namespace

void StartTickCounter() {
  Reg(kSystCsr) = 0;
  Reg(kSystRvr) = 0x00FFFFFFu;
  Reg(kSystCvr) = 0;  // any write clears the counter; it reloads from RVR
  Reg(kSystCsr) = kCsrEnable | kCsrProcessorClock;
}

uint32_t ReadTicks() { return Reg(kSystCvr) & 0x00FFFFFFu; }

}  // namespace ankletune::firmware
