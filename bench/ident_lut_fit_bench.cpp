// Speed of the LUT1 surface fit (issue 4): 200 000 samples on a 24x24 grid
// must fit in <= 2 s on the project's 2-core machine; scaling over 10^4,
// 10^5, 10^6 samples. The whole FitLut pipeline is timed (CV over the
// smoothness weights, robust Ceres fit per branch, standard errors,
// inversions), on sweeps from the synthetic generator (noise 0.5 N·m, 3 %
// outliers of 20 N·m, 1 N·m hysteresis).
#include <benchmark/benchmark.h>

#include <cstdio>

#include "controllers/sea_geometry.h"
#include "datasets/synth/sweep_generator.h"
#include "ident/lut_fit.h"

namespace {

using ankletune::controllers::SeaAnkleMoment;
using ankletune::controllers::SeaGeometry;

ankletune::datasets::CalibrationSweep MakeSweep(size_t n) {
  ankletune::datasets::synth::SweepGeneratorOptions o;
  o.n_samples = n;
  o.hysteresis_gap_nm = 1.0;
  o.seed = 7;
  const SeaGeometry geometry;
  return ankletune::datasets::synth::GenerateSweep(
      [&](double x, double q) {
        return static_cast<double>(
            SeaAnkleMoment(geometry, static_cast<float>(x), static_cast<float>(q)));
      },
      o);
}

void BM_FitLut(benchmark::State& state) {
  const std::vector<ankletune::datasets::CalibrationSweep> sweeps = {
      MakeSweep(static_cast<size_t>(state.range(0)))};
  ankletune::ident::LutFitOptions options;
  options.grid_x = 24;
  options.grid_y = 24;
  double rms = 0.0;
  for (auto _ : state) {
    const ankletune::ident::LutFitResult r = ankletune::ident::FitLut(sweeps, options);
    rms = r.report.rms_nm;
    benchmark::DoNotOptimize(r.lut1.values[0]);
  }
  state.counters["samples"] = static_cast<double>(state.range(0));
  state.counters["rms_mnm"] = benchmark::Counter(1e3 * rms);  // inlier residual RMS, mN·m
  std::fprintf(stderr, "%lld samples: inlier rms %.4f N·m\n", static_cast<long long>(state.range(0)), rms);
}
BENCHMARK(BM_FitLut)->Arg(10000)->Arg(100000)->Arg(200000)->Arg(1000000)
    ->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime()->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
