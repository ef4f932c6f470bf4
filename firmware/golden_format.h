// Golden-trajectory files: a controller run recorded on the host (inputs and
// outputs) and replayed on the firmware, which must reproduce the outputs bit
// for bit. Little-endian plain structs; the host recorder
// (tests/firmware/golden_tool.cpp) and the firmware (golden_replay_main.cpp)
// both use this header, so the layout and the output mapping exist once.
//
// Input file:  GoldenFileHeader{kGoldenInputMagic}, then per scenario a
//              GoldenScenarioHeader, the ParameterBlock image
//              (kParameterBlockSize bytes) and step_count GoldenInput.
// Output file: GoldenFileHeader{kGoldenOutputMagic}, then per scenario
//              step_count GoldenOutput.
#ifndef ANKLETUNE_FIRMWARE_GOLDEN_FORMAT_H_
#define ANKLETUNE_FIRMWARE_GOLDEN_FORMAT_H_

#include <cstdint>

#include "controllers/prosthesis_controller.h"

namespace ankletune::firmware {

inline constexpr uint32_t kGoldenInputMagic = 0x49475441u;   // "ATGI"
inline constexpr uint32_t kGoldenOutputMagic = 0x4F475441u;  // "ATGO"
inline constexpr uint32_t kGoldenVersion = 1;
inline constexpr uint32_t kGoldenMaxScenarios = 64;
inline constexpr uint32_t kGoldenMaxSteps = 100000;

struct GoldenFileHeader {
  uint32_t magic;
  uint32_t version;
  uint32_t scenario_count;
  uint32_t reserved;
};

struct GoldenScenarioHeader {
  char name[32];       // NUL-terminated, for messages
  uint32_t step_count;
  uint8_t mode;        // ControllerMode at Init()
  uint8_t reserved[3];
};

// Events applied before the step, in this order.
inline constexpr uint32_t kGoldenEventClearFaults = 1u << 0;
inline constexpr uint32_t kGoldenEventModeTibia = 1u << 1;
inline constexpr uint32_t kGoldenEventModeAdmittance = 1u << 2;

struct GoldenInput {
  uint32_t events;
  float time_s;  // trial time (not an input of Step(); kept for plots)
  float ankle_angle_rad;
  float motor_position_m;
  float tibia_gyro_rad_per_s;
  float period_s;
};

struct GoldenOutput {
  float motor_position_command_m;
  float ankle_moment_nm;
  float desired_angle_rad;
  float gait_percent;
  uint32_t faults;
  uint8_t limit_flags;
  uint8_t effective_mode;
  uint8_t safe_instant;
  uint8_t swap_pending;
  // Internal state: a difference here shows before it reaches the command.
  float admittance_offset_rad;
  float admittance_offset_rate_rad_per_s;
  float equilibrium_angle_rad;
  float tibia_angle_rad;
  float tibia_gyro_bias_rad_per_s;
  float normalised_stride_length;
  float last_good_command_m;
};

static_assert(sizeof(GoldenFileHeader) == 16);
static_assert(sizeof(GoldenScenarioHeader) == 40);
static_assert(sizeof(GoldenInput) == 24);
static_assert(sizeof(GoldenOutput) == 52);

inline void ApplyGoldenEvents(controllers::ProsthesisController* controller, uint32_t events) {
  if (events & kGoldenEventClearFaults) controller->ClearFaults();
  if (events & kGoldenEventModeTibia) controller->SetMode(controllers::ControllerMode::kTibia);
  if (events & kGoldenEventModeAdmittance) {
    controller->SetMode(controllers::ControllerMode::kAdmittance);
  }
}

inline GoldenOutput MakeGoldenOutput(const controllers::ControlOutput& out,
                                     const controllers::ProsthesisControllerState& s) {
  GoldenOutput g{};
  g.motor_position_command_m = out.motor_position_command_m;
  g.ankle_moment_nm = out.ankle_moment_nm;
  g.desired_angle_rad = out.desired_angle_rad;
  g.gait_percent = out.gait_percent;
  g.faults = out.faults;
  g.limit_flags = out.limit_flags;
  g.effective_mode = static_cast<uint8_t>(s.effective_mode);
  g.safe_instant = s.safe_instant;
  g.swap_pending = s.swap_pending;
  g.admittance_offset_rad = s.admittance.offset_rad;
  g.admittance_offset_rate_rad_per_s = s.admittance.offset_rate_rad_per_s;
  g.equilibrium_angle_rad = s.admittance.equilibrium_angle_rad;
  g.tibia_angle_rad = s.tibia.tibia_angle_rad;
  g.tibia_gyro_bias_rad_per_s = s.tibia.gyro_bias_rad_per_s;
  g.normalised_stride_length = s.tibia.normalised_stride_length;
  g.last_good_command_m = s.last_good_command_m;
  return g;
}

}  // namespace ankletune::firmware

#endif  // ANKLETUNE_FIRMWARE_GOLDEN_FORMAT_H_
