// Host side of the golden-trajectory harness (firmware/golden_format.h): the
// scenarios the firmware must reproduce bit for bit, recorded from closed-
// loop walking trials on the host series-elastic plant, and the comparison.
#ifndef ANKLETUNE_TESTS_FIRMWARE_GOLDEN_TRAJECTORY_H_
#define ANKLETUNE_TESTS_FIRMWARE_GOLDEN_TRAJECTORY_H_

#include <string>
#include <vector>

#include "controllers/parameter_block.h"
#include "firmware/golden_format.h"

namespace ankletune::firmware::host {

struct GoldenScenario {
  std::string name;
  controllers::ParameterBlock block;
  controllers::ControllerMode mode;
  std::vector<GoldenInput> inputs;
  std::vector<GoldenOutput> outputs;  // the host's
};

// Walking trials: TC and AC, K_d 10 and 20 N m/deg, B_d 0 and 3 N m s/rad,
// bilinear and bicubic tables; `steps` 1 kHz steps each with the fault
// cases injected into the sensor samples (NaN and infinite gyro, NaN angle,
// an angle beyond the LUT1 axis, motor position out of range, a bad period,
// fault acknowledgement, mode changes) and, with B_d > 0, tight travel and
// speed limits so that the command limiter engages.
std::vector<GoldenScenario> MakeGoldenScenarios(int steps);

// One closed-loop walking trial on the host plant at 1 kHz: a 0.6 s
// standstill, then strides of 1.47 s (tibia swing amplitude
// tibia_amplitude_rad, stance moment peak 71 N m); with inject_faults the
// fault cases above are written into the samples the controller sees.
std::vector<GoldenInput> RecordWalkingTrial(const controllers::ParameterBlock& block,
                                            controllers::ControllerMode mode,
                                            double tibia_amplitude_rad, int steps,
                                            bool inject_faults);

// Runs the inputs through the host's controllers/ (fills outputs).
void RunOnHost(GoldenScenario* scenario);

std::string FormatGoldenInputs(const std::vector<GoldenScenario>& scenarios);
// Inverse of FormatGoldenInputs (outputs left empty); throws
// std::runtime_error on a malformed file.
std::vector<GoldenScenario> ParseGoldenInputs(const std::string& bytes);
std::string FormatGoldenOutputs(const std::vector<GoldenScenario>& scenarios);
// Parses an output file for these scenarios; throws std::runtime_error
// naming the problem when it does not match their step counts.
std::vector<std::vector<GoldenOutput>> ParseGoldenOutputs(
    const std::string& bytes, const std::vector<GoldenScenario>& scenarios);

// Bitwise comparison; returns the differences as text lines (at most
// max_lines, then a count), empty when identical.
std::vector<std::string> CompareGoldenOutputs(const std::vector<GoldenScenario>& scenarios,
                                              const std::vector<std::vector<GoldenOutput>>& actual,
                                              size_t max_lines = 20);

}  // namespace ankletune::firmware::host

#endif  // ANKLETUNE_TESTS_FIRMWARE_GOLDEN_TRAJECTORY_H_
