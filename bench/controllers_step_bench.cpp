// One ProsthesisController::Step() on walking-like sensor input (target
// <= 1 us), in each mode and interpolation, and the 2-D table lookup alone.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "controllers/lut.h"
#include "controllers/prosthesis_controller.h"

namespace {

using namespace ankletune::controllers;

// A stride of inputs at 1 kHz, precomputed so the loop measures Step() only.
std::vector<SensorSample> StrideInputs() {
  constexpr double kPi = 3.14159265358979323846;
  std::vector<SensorSample> v(1470);
  for (size_t i = 0; i < v.size(); ++i) {
    const double t = static_cast<double>(i) * 1e-3, w = 2.0 * kPi / 1.47;
    v[i] = SensorSample{static_cast<float>(0.1 * std::sin(w * t)),
                        static_cast<float>(0.002 * std::sin(w * t + 0.4)),
                        static_cast<float>(0.3 * w * std::sin(w * t))};
  }
  return v;
}

void BM_Step(benchmark::State& state) {
  const auto mode = static_cast<ControllerMode>(state.range(0));
  const auto interp = static_cast<Interpolation>(state.range(1));
  static ProsthesisController ctl;
  ParameterBlock p = MakeDefaultParameterBlock();
  p.interpolation = static_cast<uint8_t>(interp);
  SealParameterBlock(&p);
  ctl.Init(p, mode);
  const std::vector<SensorSample> in = StrideInputs();
  size_t i = 0;
  for (auto _ : state) {
    ControlOutput o = ctl.Step(in[i], 1e-3f);
    benchmark::DoNotOptimize(o);
    if (++i == in.size()) i = 0;
  }
  state.SetLabel(std::string(mode == ControllerMode::kAdmittance ? "AC" : "TC") +
                 (interp == Interpolation::kCubic ? " cubic" : " linear"));
}
BENCHMARK(BM_Step)->Args({1, 0})->Args({1, 1})->Args({0, 0})->Args({0, 1});

void BM_Lut2dEvaluate(benchmark::State& state) {
  const auto interp = static_cast<Interpolation>(state.range(0));
  static const ParameterBlock p = MakeDefaultParameterBlock();
  float x = -0.01f;
  for (auto _ : state) {
    LutResult r = Evaluate(p.lut1, x, 0.05f, interp);
    benchmark::DoNotOptimize(r);
    x += 1e-5f;
    if (x > 0.019f) x = -0.01f;
  }
}
BENCHMARK(BM_Lut2dEvaluate)->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
