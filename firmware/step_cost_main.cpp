// step_cost.elf: instructions per ProsthesisController::Step() on the
// Cortex-M7, for every scenario of a golden input file (TC/AC, bilinear/
// bicubic, K_d, B_d). Run under `qemu-system-arm -icount shift=7,align=off`:
// SysTick then counts virtual time, 2^7 ns per guest instruction
// (cycle_counter.h). The program calibrates the tick count of a loop of
// known length (2 instructions per iteration) and of an empty measurement,
// and reports per scenario the mean and worst instructions of a step, and
// the stack high-water mark.
#include <cstring>

#include "controllers/parameter_block.h"
#include "controllers/prosthesis_controller.h"
#include "firmware/command_line.h"
#include "firmware/cycle_counter.h"
#include "firmware/golden_format.h"
#include "firmware/host_file.h"
#include "firmware/semihosting.h"
#include "firmware/stack_paint.h"

namespace fw = ankletune::firmware;
namespace ctl = ankletune::controllers;

namespace {

constexpr uint32_t kChunkSteps = 128;
constexpr uint32_t kCalibrationIterations = 10000;

ctl::ProsthesisController g_controller;
ctl::ParameterBlock g_block;
fw::GoldenInput g_inputs[kChunkSteps];

// Exactly 2 instructions per iteration (subs, bne).
__attribute__((noinline)) void CountedLoop(uint32_t iterations) {
  asm volatile(
      "1: subs %0, %0, #1\n\t"
      "bne 1b"
      : "+r"(iterations)
      :
      : "cc");
}

// Ticks of an empty measurement (two counter reads).
uint32_t EmptyTicks() {
  const uint32_t t0 = fw::ReadTicks();
  const uint32_t t1 = fw::ReadTicks();
  return fw::TicksBetween(t0, t1);
}

void PrintMilli(const char* label, uint64_t milli) {
  // "label <integer>.<3 digits>"
  char line[96];
  size_t n = std::strlen(label);
  if (n > 60) n = 60;
  std::memcpy(line, label, n);
  char digits[24];
  int d = 0;
  uint64_t v = milli;
  do {
    digits[d++] = static_cast<char>('0' + v % 10);
    v /= 10;
  } while (v != 0 || d < 4);
  while (d > 0) {
    if (d == 3) line[n++] = '.';
    line[n++] = digits[--d];
  }
  line[n++] = '\n';
  line[n] = '\0';
  fw::HostPrint(line);
}

}  // namespace

extern "C" int FirmwareMain() {
  const fw::CommandLine cl;
  if (!cl.ok() || cl.count() != 2) {
    fw::HostPrint("usage: step_cost GOLDEN_INPUT\n");
    return fw::kExitUsage;
  }
  fw::HostFile in(cl.arg(1), false);
  if (!in.ok()) return fw::kExitOpenFailed;
  fw::GoldenFileHeader h{};
  if (!in.ReadExact(&h, sizeof h) || h.magic != fw::kGoldenInputMagic ||
      h.version != fw::kGoldenVersion || h.scenario_count > fw::kGoldenMaxScenarios) {
    return fw::kExitBadInput;
  }
  fw::StartTickCounter();
  const uint32_t empty = EmptyTicks();
  const uint32_t t0 = fw::ReadTicks();
  CountedLoop(kCalibrationIterations);
  const uint32_t t1 = fw::ReadTicks();
  const uint32_t loop_ticks = fw::TicksBetween(t0, t1) - empty;
  // ticks per instruction x 1000 (the loop: 2 per iteration, plus call/return).
  const uint64_t milli_ticks_per_instr =
      (uint64_t{loop_ticks} * 1000u) / (2u * kCalibrationIterations);
  if (milli_ticks_per_instr == 0) {
    fw::HostPrint("step_cost: SysTick does not advance (run QEMU with -icount)\n");
    return fw::kExitCheckFailed;
  }
  fw::HostPrintU32("calibration empty_ticks ", empty);
  fw::HostPrintU32("calibration loop_ticks ", loop_ticks);
  PrintMilli("calibration ticks_per_instruction ", milli_ticks_per_instr);
  for (uint32_t k = 0; k < h.scenario_count; ++k) {
    fw::GoldenScenarioHeader sh{};
    if (!in.ReadExact(&sh, sizeof sh) || !in.ReadExact(&g_block, sizeof g_block)) {
      return fw::kExitShortRead;
    }
    sh.name[sizeof sh.name - 1] = '\0';
    g_controller.Init(g_block, static_cast<ctl::ControllerMode>(sh.mode));
    uint64_t total = 0;
    uint32_t worst = 0;
    for (uint32_t done = 0; done < sh.step_count;) {
      const uint32_t n = sh.step_count - done < kChunkSteps ? sh.step_count - done : kChunkSteps;
      if (!in.ReadExact(g_inputs, n * sizeof(fw::GoldenInput))) return fw::kExitShortRead;
      for (uint32_t i = 0; i < n; ++i) {
        const fw::GoldenInput& s = g_inputs[i];
        fw::ApplyGoldenEvents(&g_controller, s.events);
        const uint32_t a = fw::ReadTicks();
        g_controller.Step(
            ctl::SensorSample{s.ankle_angle_rad, s.motor_position_m, s.tibia_gyro_rad_per_s},
            s.period_s);
        const uint32_t b = fw::ReadTicks();
        const uint32_t ticks = fw::TicksBetween(a, b) - empty;
        total += ticks;
        if (ticks > worst) worst = ticks;
      }
      done += n;
    }
    char label[80];
    std::strcpy(label, "step ");
    std::strcat(label, sh.name);
    std::strcat(label, " mean_instructions ");
    PrintMilli(label, (total * 1000000u / (sh.step_count == 0 ? 1 : sh.step_count)) /
                          milli_ticks_per_instr);
    std::strcpy(label, "step ");
    std::strcat(label, sh.name);
    std::strcat(label, " max_instructions ");
    PrintMilli(label, (uint64_t{worst} * 1000000u) / milli_ticks_per_instr);
  }
  fw::HostPrintU32("sizeof ProsthesisController ", sizeof(ctl::ProsthesisController));
  fw::HostPrintU32("sizeof ParameterBlock ", sizeof(ctl::ParameterBlock));
  fw::HostPrintU32("stack high_water_bytes ", fw::StackHighWaterBytes());
  return fw::kExitOk;
}
