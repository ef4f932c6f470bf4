// push_replay.elf: the device side of a parameter push in QEMU. Boots with
// the compiled-in set (boot_parameter_set.h), then replays a push input
// file (push_replay.h): the host's CAN frames of a recorded push at their
// times, while the controller walks the recorded gait at 1 kHz. Writes the
// receiver's answers, every controller output and a summary.
//
//   ... -semihosting-config enable=on,target=native,arg=push_replay,arg=IN,
//       arg=ANSWERS,arg=STEPS,arg=SUMMARY
//
// Exit status: host_file.h (the comparison is the host's).
#include "firmware/boot_parameter_set.h"
#include "firmware/command_line.h"
#include "firmware/host_file.h"
#include "firmware/push_replay.h"
#include "firmware/semihosting.h"
#include "firmware/stack_paint.h"

namespace fw = ankletune::firmware;

namespace {

constexpr uint32_t kChunk = 64;

// Writes answers as they come (a tick yields at most a few).
class FileSink final : public fw::PushAnswerSink {
 public:
  explicit FileSink(fw::HostFile* file) : file_(file) {}
  void Answer(const fw::PushFrame& frame) override {
    ok_ = ok_ && file_->WriteAll(&frame, sizeof frame);
    ++count_;
  }
  bool ok() const { return ok_; }
  uint32_t count() const { return count_; }

 private:
  fw::HostFile* file_;
  bool ok_ = true;
  uint32_t count_ = 0;
};

fw::GoldenInput g_samples[kChunk];
fw::GoldenOutput g_outputs[kChunk];
fw::PushFrame g_due[32];

int Replay(const fw::CommandLine& cl) {
  fw::HostFile samples(cl.arg(1), false);
  fw::HostFile frames(cl.arg(1), false);
  fw::HostFile answers(cl.arg(2), true);
  fw::HostFile steps(cl.arg(3), true);
  fw::HostFile summary(cl.arg(4), true);
  if (!samples.ok() || !frames.ok() || !answers.ok() || !steps.ok() || !summary.ok()) {
    return fw::kExitOpenFailed;
  }
  fw::PushInputHeader h{};
  if (!samples.ReadExact(&h, sizeof h)) return fw::kExitShortRead;
  if (h.magic != fw::kPushInputMagic || h.version != fw::kPushVersion ||
      h.step_count > fw::kPushMaxSteps || h.frame_count > fw::kPushMaxFrames || h.mode > 1) {
    return fw::kExitBadInput;
  }
  if (!frames.Seek(sizeof h + h.step_count * sizeof(fw::GoldenInput))) return fw::kExitBadInput;

  fw::PushReplayDevice::Options options;
  options.node = h.node;
  options.firmware_version = h.firmware_version;
  options.mode = static_cast<ankletune::controllers::ControllerMode>(h.mode);
  static fw::PushReplayDevice device(options, fw::BootImage(), fw::BootImageSize(),
                                     fw::BootGeneration());
  if (!device.ok()) {
    fw::HostPrint("push_replay: the compiled-in parameter set was refused\n");
    return fw::kExitCheckFailed;
  }
  FileSink sink(&answers);
  uint32_t frames_read = 0;
  bool have_next = false;
  fw::PushFrame next{};
  for (uint32_t done = 0; done < h.step_count;) {
    const uint32_t n = h.step_count - done < kChunk ? h.step_count - done : kChunk;
    if (!samples.ReadExact(g_samples, n * sizeof(fw::GoldenInput))) return fw::kExitShortRead;
    for (uint32_t i = 0; i < n; ++i) {
      const uint32_t step = done + i;
      const uint32_t tick_end_us = (step + 1) * fw::kPushTickUs;
      uint32_t due = 0;
      for (;;) {
        if (!have_next && frames_read < h.frame_count) {
          if (!frames.ReadExact(&next, sizeof next)) return fw::kExitShortRead;
          ++frames_read;
          have_next = true;
        }
        if (!have_next || next.time_us >= tick_end_us) break;
        if (due == sizeof g_due / sizeof g_due[0]) return fw::kExitBadInput;
        g_due[due++] = next;
        have_next = false;
      }
      g_outputs[i] = device.Tick(step, g_samples[i], g_due, due, &sink);
    }
    if (!steps.WriteAll(g_outputs, n * sizeof(fw::GoldenOutput))) return fw::kExitWriteFailed;
    done += n;
  }
  if (!sink.ok()) return fw::kExitWriteFailed;
  fw::PushOutputHeader s = device.Summary();
  s.step_count = h.step_count;
  s.answer_count = sink.count();
  if (!summary.WriteAll(&s, sizeof s)) return fw::kExitWriteFailed;
  fw::HostPrintU32("push_replay: frames delivered ", frames_read);
  fw::HostPrintU32("push_replay: answers ", sink.count());
  fw::HostPrintU32("push_replay: sizeof CanReceiver ", sizeof(ankletune::controllers::CanReceiver));
  fw::HostPrintU32("push_replay: sizeof PushReplayDevice ", sizeof(fw::PushReplayDevice));
  fw::HostPrintU32("push_replay: stack high-water bytes ", fw::StackHighWaterBytes());
  return fw::kExitOk;
}

}  // namespace

extern "C" int FirmwareMain() {
  const fw::CommandLine cl;
  if (!cl.ok() || cl.count() != 5) {
    fw::HostPrint("usage: push_replay INPUT ANSWERS STEPS SUMMARY\n");
    return fw::kExitUsage;
  }
  return Replay(cl);
}
