// golden_replay.elf: replays a golden-trajectory input file (golden_format.h)
// through controllers/ on the Cortex-M7 and writes every output, for the
// host to compare bit for bit with its own run.
//
//   qemu-system-arm -M mps2-an500 ... -kernel golden_replay.elf
//       -semihosting-config enable=on,target=native,arg=golden_replay,arg=IN,arg=OUT
//
// Exit status: host_file.h; also prints the stack high-water mark.
#include <cstring>

#include "controllers/parameter_block.h"
#include "controllers/prosthesis_controller.h"
#include "firmware/command_line.h"
#include "firmware/golden_format.h"
#include "firmware/host_file.h"
#include "firmware/semihosting.h"
#include "firmware/stack_paint.h"

namespace fw = ankletune::firmware;
namespace ctl = ankletune::controllers;

namespace {

constexpr uint32_t kChunkSteps = 128;

// Static: the controller (two parameter buffers) and the block image are too
// large for the stack and there is no heap.
ctl::ProsthesisController g_controller;
ctl::ParameterBlock g_block;
fw::GoldenInput g_inputs[kChunkSteps];
fw::GoldenOutput g_outputs[kChunkSteps];

int ReplayScenario(fw::HostFile* in, fw::HostFile* out) {
  fw::GoldenScenarioHeader sh{};
  if (!in->ReadExact(&sh, sizeof sh)) return fw::kExitShortRead;
  if (sh.step_count > fw::kGoldenMaxSteps || sh.mode > 1) return fw::kExitBadInput;
  if (!in->ReadExact(&g_block, sizeof g_block)) return fw::kExitShortRead;
  // The host chose valid blocks; Init() validates again and would fall back
  // to the defaults (and latch kParameterRejected, visible in the outputs).
  g_controller.Init(g_block, static_cast<ctl::ControllerMode>(sh.mode));
  for (uint32_t done = 0; done < sh.step_count;) {
    const uint32_t n = sh.step_count - done < kChunkSteps ? sh.step_count - done : kChunkSteps;
    if (!in->ReadExact(g_inputs, n * sizeof(fw::GoldenInput))) return fw::kExitShortRead;
    for (uint32_t i = 0; i < n; ++i) {
      const fw::GoldenInput& s = g_inputs[i];
      fw::ApplyGoldenEvents(&g_controller, s.events);
      const ctl::ControlOutput o = g_controller.Step(
          ctl::SensorSample{s.ankle_angle_rad, s.motor_position_m, s.tibia_gyro_rad_per_s},
          s.period_s);
      g_outputs[i] = fw::MakeGoldenOutput(o, g_controller.state());
    }
    if (!out->WriteAll(g_outputs, n * sizeof(fw::GoldenOutput))) return fw::kExitWriteFailed;
    done += n;
  }
  return fw::kExitOk;
}

}  // namespace

extern "C" int FirmwareMain() {
  const fw::CommandLine cl;
  if (!cl.ok() || cl.count() != 3) {
    fw::HostPrint("usage: golden_replay INPUT OUTPUT\n");
    return fw::kExitUsage;
  }
  fw::HostFile in(cl.arg(1), false);
  fw::HostFile out(cl.arg(2), true);
  if (!in.ok() || !out.ok()) return fw::kExitOpenFailed;
  fw::GoldenFileHeader h{};
  if (!in.ReadExact(&h, sizeof h)) return fw::kExitShortRead;
  if (h.magic != fw::kGoldenInputMagic || h.version != fw::kGoldenVersion ||
      h.scenario_count > fw::kGoldenMaxScenarios) {
    return fw::kExitBadInput;
  }
  const fw::GoldenFileHeader oh{fw::kGoldenOutputMagic, fw::kGoldenVersion, h.scenario_count, 0};
  if (!out.WriteAll(&oh, sizeof oh)) return fw::kExitWriteFailed;
  for (uint32_t i = 0; i < h.scenario_count; ++i) {
    const int status = ReplayScenario(&in, &out);
    if (status != fw::kExitOk) return status;
  }
  fw::HostPrintU32("golden_replay: scenarios ", h.scenario_count);
  fw::HostPrintU32("golden_replay: stack high-water bytes ", fw::StackHighWaterBytes());
  return fw::kExitOk;
}
