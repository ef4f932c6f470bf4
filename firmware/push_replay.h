// The device side of a parameter push, replayed: the controllers/ CAN
// receiver behind the real parameter hooks (validator, safe instants from
// the running ProsthesisController), fed the host's frames of a recorded
// push at their times while the controller walks a recorded gait at 1 kHz.
// The firmware (push_replay_main.cpp) and the host check
// (tests/firmware/push_tool.cpp) run this same code; the file layout
// (push_format.h) carries the inputs and what the device said and did.
//
// One tick (1 ms, tick i at now_ms = i): Step() the controller with sample
// i, hand the receiver every host frame due before tick i + 1
// (HandleFrame), Poll() it (a pending commit is handed to the controller
// when it reports a safe instant; the controller applies it at its next
// Step()), and collect what the receiver transmits.
#ifndef ANKLETUNE_FIRMWARE_PUSH_REPLAY_H_
#define ANKLETUNE_FIRMWARE_PUSH_REPLAY_H_

#include <cstdint>

#include "controllers/can_frame.h"
#include "controllers/can_parameter_hooks.h"
#include "controllers/can_receiver.h"
#include "controllers/prosthesis_controller.h"
#include "firmware/golden_format.h"

namespace ankletune::firmware {

inline constexpr uint32_t kPushInputMagic = 0x49505441u;   // "ATPI"
inline constexpr uint32_t kPushOutputMagic = 0x4F505441u;  // "ATPO"
inline constexpr uint32_t kPushVersion = 1;
inline constexpr uint32_t kPushMaxFrames = 20000;
inline constexpr uint32_t kPushMaxSteps = 60000;
inline constexpr uint32_t kPushTickUs = 1000;
inline constexpr uint32_t kNoStep = 0xFFFFFFFFu;

// Input: PushInputHeader, step_count GoldenInput, frame_count PushFrame
// (host frames, times non-decreasing).
struct PushInputHeader {
  uint32_t magic;
  uint32_t version;
  uint32_t step_count;
  uint32_t frame_count;
  uint8_t node;
  uint8_t mode;  // ControllerMode the device runs
  uint8_t reserved[2];
  uint32_t firmware_version;  // the device's, for the envelope range check
};

struct PushFrame {
  uint32_t time_us;  // since the start of the replay (tick i starts at i * 1000)
  controllers::CanFrame frame;
};

// Output: PushOutputHeader, answer_count PushFrame (device frames, stamped
// with the tick that sent them), step_count GoldenOutput.
struct PushOutputHeader {
  uint32_t magic;
  uint32_t version;
  uint32_t step_count;
  uint32_t answer_count;
  uint32_t commit_step;        // first step run with another set than the boot set (kNoStep: none)
  uint32_t active_image_id;    // after the last tick
  uint32_t active_generation;
  uint32_t swaps_applied;
  uint32_t boot_image_id;
  uint32_t tx_overflows;
  uint32_t controller_image_id;  // seal (crc32) of the set the controller runs
};

static_assert(sizeof(PushInputHeader) == 24);
static_assert(sizeof(PushFrame) == 4 + sizeof(controllers::CanFrame));
static_assert(sizeof(PushOutputHeader) == 44);

// Where the receiver's answers go.
class PushAnswerSink {
 public:
  virtual void Answer(const PushFrame& frame) = 0;

 protected:
  ~PushAnswerSink() = default;
};

class PushReplayDevice {
 public:
  struct Options {
    uint8_t node = 1;
    uint32_t firmware_version = 0;
    controllers::ControllerMode mode = controllers::ControllerMode::kTibia;
  };

  // Boots with `image` (a sealed ParameterBlock) active in slot 0 and in the
  // controller. ok() is false if either refused it.
  PushReplayDevice(const Options& options, const uint8_t* image, uint32_t size,
                   uint32_t generation);
  PushReplayDevice(const PushReplayDevice&) = delete;
  PushReplayDevice& operator=(const PushReplayDevice&) = delete;

  bool ok() const { return ok_; }
  // Tick `step`: controller step first; then the frames due (the caller
  // passes those with time_us < (step + 1) * kPushTickUs), then Poll().
  GoldenOutput Tick(uint32_t step, const GoldenInput& sample, const PushFrame* frames,
                    uint32_t count, PushAnswerSink* sink);
  // The output header after the last tick (answer_count, step_count left 0).
  PushOutputHeader Summary() const;

 private:
  void Drain(uint32_t step, PushAnswerSink* sink);

  controllers::ProsthesisController controller_;
  controllers::CanParameterHooks hooks_;
  controllers::MemoryNorFlash flash_;
  controllers::CanReceiver receiver_;
  uint32_t boot_image_id_ = 0;
  uint32_t commit_step_ = kNoStep;
  bool ok_ = false;
};

}  // namespace ankletune::firmware

#endif  // ANKLETUNE_FIRMWARE_PUSH_REPLAY_H_
