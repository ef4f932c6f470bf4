// firmware_golden_tool: the host half of the golden-trajectory harness.
//   firmware_golden_tool record INPUTS EXPECTED [STEPS]   record the
//       scenarios (closed loop on the host plant): every input, and every
//       output of the host's controllers/; check that they cover every
//       fault case
//   firmware_golden_tool compare INPUTS EXPECTED FIRMWARE_OUTPUTS   compare
//       the firmware's outputs with the recorded ones bit for bit (and the
//       recording with a fresh host run of INPUTS); exit 1 on any difference
//       (each is printed)
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "controllers/safety.h"
#include "datasets/atomic_file.h"
#include "tests/firmware/golden_trajectory.h"

namespace fh = ankletune::firmware::host;
namespace c = ankletune::controllers;

namespace {

// Files through datasets/ (outputs via temp file + rename).
std::string ReadAll(const std::string& path) { return ankletune::datasets::ReadFile(path); }
void WriteAll(const std::string& path, const std::string& bytes) {
  ankletune::datasets::WriteFileAtomic(path, bytes);
}

// The recorded run must exercise what the harness claims to compare.
void CheckCoverage(const std::vector<fh::GoldenScenario>& scenarios) {
  uint32_t faults = 0;
  uint32_t limits = 0;
  bool admittance_effective = false;
  for (const fh::GoldenScenario& s : scenarios) {
    for (const auto& o : s.outputs) {
      faults |= o.faults;
      limits |= o.limit_flags;
      admittance_effective |= o.effective_mode == 1;
    }
  }
  const c::Fault needed_faults[] = {c::Fault::kGyroNotFinite, c::Fault::kGyroOutOfRange,
                                    c::Fault::kAngleNotFinite, c::Fault::kMotorPositionOutOfRange,
                                    c::Fault::kPeriodInvalid};
  for (c::Fault f : needed_faults) {
    if (!(faults & c::FaultBit(f))) {
      throw std::runtime_error("recorded run never raises fault bit " +
                               std::to_string(static_cast<int>(f)));
    }
  }
  const c::LimitFlag needed_limits[] = {c::LimitFlag::kMotorPositionClamped,
                                        c::LimitFlag::kMotorRateClamped,
                                        c::LimitFlag::kLutClamped};
  for (c::LimitFlag f : needed_limits) {
    if (!(limits & c::LimitBit(f))) {
      throw std::runtime_error("recorded run never sets limit flag " +
                               std::to_string(static_cast<int>(f)));
    }
  }
  if (!admittance_effective) throw std::runtime_error("recorded run never runs the AC");
}

int Run(int argc, char** argv) {
  if (argc >= 4 && std::strcmp(argv[1], "record") == 0) {
    const int steps = argc >= 5 ? std::atoi(argv[4]) : 3000;
    if (steps < 1000 || steps > 20000) throw std::runtime_error("STEPS must be in [1000, 20000]");
    const auto scenarios = fh::MakeGoldenScenarios(steps);
    CheckCoverage(scenarios);
    WriteAll(argv[2], fh::FormatGoldenInputs(scenarios));
    WriteAll(argv[3], fh::FormatGoldenOutputs(scenarios));
    std::printf("recorded %zu scenarios x %d steps into %s and %s\n", scenarios.size(), steps,
                argv[2], argv[3]);
    return 0;
  }
  if (argc == 5 && std::strcmp(argv[1], "compare") == 0) {
    auto scenarios = fh::ParseGoldenInputs(ReadAll(argv[2]));
    size_t steps = 0;
    for (fh::GoldenScenario& s : scenarios) {
      fh::RunOnHost(&s);
      steps += s.outputs.size();
    }
    if (fh::FormatGoldenOutputs(scenarios) != ReadAll(argv[3])) {
      throw std::runtime_error(std::string(argv[3]) + " is not what the host computes from " +
                               argv[2]);
    }
    const auto expected = fh::ParseGoldenOutputs(ReadAll(argv[3]), scenarios);
    for (size_t k = 0; k < scenarios.size(); ++k) scenarios[k].outputs = expected[k];
    const auto actual = fh::ParseGoldenOutputs(ReadAll(argv[4]), scenarios);
    const auto diffs = fh::CompareGoldenOutputs(scenarios, actual);
    for (const std::string& line : diffs) std::printf("DIFFERENT: %s\n", line.c_str());
    if (!diffs.empty()) return 1;
    std::printf("identical: %zu scenarios, %zu steps, every output bit for bit\n",
                scenarios.size(), steps);
    return 0;
  }
  std::fprintf(stderr, "usage: %s record INPUTS EXPECTED [STEPS] | compare INPUTS EXPECTED OUTPUTS\n", argv[0]);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return Run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "firmware_golden_tool: %s\n", e.what());
    return 1;
  }
}
