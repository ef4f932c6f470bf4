// Reset handler, vector table and the C++ runtime pieces a freestanding
// Cortex-M7 program needs, for the mps2-an500 board (mps2_an500.ld).
//
// Reset: enable the FPU (CPACR CP10/CP11 full access; before any floating-
// point instruction), copy .data from flash, zero .bss, paint the stack,
// run the static constructors, call FirmwareMain() and report its return value as
// the QEMU exit status (semihosting). Any fault or unexpected interrupt ends
// the emulation with kFaultExitStatus, so a crash fails a test rather than
// hanging it.
//
// No heap: there is no _sbrk, and the link wraps malloc, free, calloc,
// realloc, operator new/delete and the exception allocator
// (firmware/CMakeLists.txt, -Wl,--wrap=...) without defining the wrappers,
// so any code that reaches one of them fails to link.
#include <cstdint>

#include "firmware/semihosting.h"
#include "firmware/stack_paint.h"

extern "C" {
extern uint32_t __data_load__;
extern uint32_t __data_start__;
extern uint32_t __data_end__;
extern uint32_t __bss_start__;
extern uint32_t __bss_end__;
extern uint32_t __stack_top__;
extern void (*__preinit_array_start[])();
extern void (*__preinit_array_end[])();
extern void (*__init_array_start[])();
extern void (*__init_array_end[])();

int FirmwareMain();  // each ELF's program (main() may not be called in C++)
[[noreturn]] void Reset_Handler();
[[noreturn]] void Fault_Handler();
}

namespace {

constexpr uint32_t kFaultExitStatus = 0xFA;
constexpr uintptr_t kCpacr = 0xE000ED88u;
constexpr int kVectorCount = 16 + 32;  // system exceptions + the board's IRQs in use

struct VectorTable {
  const void* initial_stack;
  void (*handlers[kVectorCount - 1])();
};

constexpr VectorTable MakeVectorTable() {
  VectorTable t{&__stack_top__, {}};
  t.handlers[0] = Reset_Handler;
  for (int i = 1; i < kVectorCount - 1; ++i) t.handlers[i] = Fault_Handler;
  return t;
}

}  // namespace

__attribute__((section(".isr_vector"), used)) const VectorTable kVectorTable = MakeVectorTable();

extern "C" void Fault_Handler() {
  ankletune::firmware::HostPrint("firmware: fault or unexpected interrupt\n");
  ankletune::firmware::HostExit(kFaultExitStatus);
}

extern "C" void Reset_Handler() {
  volatile uint32_t* cpacr = reinterpret_cast<volatile uint32_t*>(kCpacr);
  *cpacr = *cpacr | (0xFu << 20);
  asm volatile("dsb\n\tisb" ::: "memory");
  for (uint32_t *src = &__data_load__, *dst = &__data_start__; dst < &__data_end__;) {
    *dst++ = *src++;
  }
  for (uint32_t* dst = &__bss_start__; dst < &__bss_end__;) *dst++ = 0;
  ankletune::firmware::PaintStack();
  for (auto** f = __preinit_array_start; f < __preinit_array_end; ++f) (*f)();
  for (auto** f = __init_array_start; f < __init_array_end; ++f) (*f)();
  ankletune::firmware::HostExit(static_cast<uint32_t>(FirmwareMain()));
}

// A pure virtual call cannot happen in correct code; fail loudly if it does.
extern "C" void __cxa_pure_virtual() { Fault_Handler(); }
