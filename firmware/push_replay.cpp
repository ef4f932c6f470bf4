// Replayed device side of a push (see push_replay.h).
#include "firmware/push_replay.h"

#include <cstring>

#include "controllers/can_protocol.h"

namespace ankletune::firmware {
namespace ctl = ankletune::controllers;
namespace {

ctl::CanReceiverConfig ReceiverConfig(const PushReplayDevice::Options& o) {
  ctl::CanReceiverConfig c;
  c.node_id = o.node;
  c.schema_id = ctl::kParameterSchemaVersion;
  c.firmware_version = o.firmware_version;
  return c;
}

// The receiver's two slots: NOR flash in the flash region of the memory map
// (section .nv_slots, firmware/mps2_an500.ld), not RAM; the host tools'
// replay keeps them in an ordinary array.
#if defined(__arm__)
__attribute__((section(".nv_slots"), aligned(ctl::kNorFlashSectorBytes)))
#endif
uint8_t g_slot_flash[ctl::kCanSlotsFlashBytes];

}  // namespace

PushReplayDevice::PushReplayDevice(const Options& options, const uint8_t* image, uint32_t size,
                                   uint32_t generation)
    : hooks_(&controller_),
      flash_(g_slot_flash, sizeof g_slot_flash, ctl::kNorFlashSectorBytes),
      receiver_(ReceiverConfig(options), &hooks_, &flash_) {
  if (size != sizeof(ctl::ParameterBlock)) return;
  boot_image_id_ = ctl::CanImageId(image, size);
  // Receiver first: InstallActive() hands the image to the hooks, which ask
  // the controller for a swap; Init() then starts the controller clean with
  // the same set (no swap left pending).
  ok_ = receiver_.config_ok() && receiver_.InstallActive(image, size, generation) &&
        controller_.Init(image, size, options.mode) == ctl::ParameterFault::kNone;
}

void PushReplayDevice::Drain(uint32_t step, PushAnswerSink* sink) {
  PushFrame out{};
  while (receiver_.PopTx(&out.frame)) {
    out.time_us = step * kPushTickUs;
    sink->Answer(out);
  }
}

GoldenOutput PushReplayDevice::Tick(uint32_t step, const GoldenInput& sample,
                                    const PushFrame* frames, uint32_t count,
                                    PushAnswerSink* sink) {
  ApplyGoldenEvents(&controller_, sample.events);
  const ctl::ControlOutput o = controller_.Step(
      ctl::SensorSample{sample.ankle_angle_rad, sample.motor_position_m,
                        sample.tibia_gyro_rad_per_s},
      sample.period_s);
  const GoldenOutput step_output = MakeGoldenOutput(o, controller_.state());
  if (commit_step_ == kNoStep && controller_.active_parameters().crc32 != boot_image_id_) {
    commit_step_ = step;
  }
  for (uint32_t i = 0; i < count; ++i) {
    receiver_.HandleFrame(frames[i].frame, step);
    Drain(step, sink);
  }
  receiver_.Poll(step);
  Drain(step, sink);
  return step_output;
}

PushOutputHeader PushReplayDevice::Summary() const {
  PushOutputHeader h{};
  h.magic = kPushOutputMagic;
  h.version = kPushVersion;
  h.commit_step = commit_step_;
  h.active_image_id = receiver_.active().crc32;
  h.active_generation = receiver_.active().generation;
  h.swaps_applied = controller_.state().swaps_applied;
  h.controller_image_id = controller_.active_parameters().crc32;
  h.boot_image_id = boot_image_id_;
  h.tx_overflows = receiver_.tx_overflows();
  return h;
}

}  // namespace ankletune::firmware
