// Built with -fno-exceptions -fno-rtti together with the controllers/
// sources (tests/controllers/CMakeLists.txt): proves the embedded module
// needs neither, and drives it through the paths the device uses. Plain
// main, no test framework: exit status 0 when every check holds.
#include <cmath>
#include <cstdio>

#include "controllers/parameter_block.h"
#include "controllers/prosthesis_controller.h"

namespace {

int g_failures = 0;

void Check(bool ok, const char* what) {
  if (!ok) {
    std::printf("FAILED: %s\n", what);
    ++g_failures;
  }
}

}  // namespace

int main() {
  using namespace ankletune::controllers;
  static ProsthesisController ctl;
  static ParameterBlock params = MakeDefaultParameterBlock();
  Check(ValidateParameterBlock(params) == ParameterFault::kNone, "default block validates");
  Check(Crc32("123456789", 9) == 0xCBF43926u, "CRC-32 check value");
  Check(ctl.Init(params, ControllerMode::kAdmittance) == ParameterFault::kNone, "init");

  constexpr double kPi = 3.14159265358979323846;
  bool finite = true;
  for (int i = 0; i < 20000; ++i) {
    const double t = i * 1e-3, w = 2.0 * kPi / 1.47;
    SensorSample s{static_cast<float>(0.08 * std::sin(w * t)),
                   static_cast<float>(0.002 * std::sin(w * t + 0.4)),
                   static_cast<float>(0.3 * w * std::sin(w * t))};
    const ControlOutput o = ctl.Step(s, 1e-3f);
    finite = finite && std::isfinite(o.motor_position_command_m) &&
             std::isfinite(o.ankle_moment_nm) && std::isfinite(o.desired_angle_rad);
  }
  Check(finite, "outputs finite over 20 s of walking input");
  Check(ctl.state().last_output.faults == 0u, "no faults on plausible input");

  const float held = ctl.state().last_output.motor_position_command_m;
  const ControlOutput f = ctl.Step(SensorSample{0.0f, 0.0f, std::nanf("")}, 1e-3f);
  Check((f.faults & FaultBit(Fault::kGyroNotFinite)) != 0u, "NaN gyro flagged");
  Check(f.motor_position_command_m == held, "NaN gyro holds the command");

  static ParameterBlock bad = MakeDefaultParameterBlock();
  bad.admittance.k_d_nm_per_rad = 100.0f * kNmPerDegInNmPerRad;
  SealParameterBlock(&bad);
  Check(ctl.RequestParameterSwap(bad) == ParameterFault::kKdOutOfRange, "K_d range refused");

  std::printf("%s (%d failed)\n", g_failures == 0 ? "embedded rules: ok" : "embedded rules: FAILED",
              g_failures);
  return g_failures == 0 ? 0 : 1;
}
