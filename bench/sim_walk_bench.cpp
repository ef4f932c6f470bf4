// Simulation speed: a whole 200-stride trial (5 warm-up strides, recording,
// session) on rigid and compliant ground with the TC and the AC in the
// loop, timed in CPU seconds of the one thread that runs it; the counter
// real_time_factor is simulated seconds per CPU second (the issue asks for
// >= 50x real time on one core, 200 strides in <= 6 s).
#include <benchmark/benchmark.h>

#include "sim/simulate.h"

namespace {

using ankletune::sim::SimulationConfig;

void BM_SimulateWalk(benchmark::State& state) {
  SimulationConfig config;
  config.strides = static_cast<int>(state.range(0));
  config.warmup_strides = 5;
  const double k = static_cast<double>(state.range(1)) * 1e3;
  if (k > 0.0) config.k_left_n_per_m = config.k_right_n_per_m = k;
  if (state.range(2) > 0) {
    config.controller = ankletune::datasets::ControllerKind::kAdmittance;
    config.k_d_nm_per_rad = static_cast<double>(state.range(2)) * 57.29577951308232;
  }
  double simulated_s = 0.0;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    config.seed = seed++;
    const auto result = ankletune::sim::Simulate(config);
    simulated_s += result.summary.simulated_time_s;
    benchmark::DoNotOptimize(result.session.prosthesis.size());
  }
  state.counters["real_time_factor"] =
      benchmark::Counter(simulated_s, benchmark::Counter::kIsRate);
}

// strides, terrain kN/m (0 = rigid), K_d N m/deg (0 = TC)
BENCHMARK(BM_SimulateWalk)
    ->Args({200, 0, 0})
    ->Args({200, 25, 15})
    ->Args({200, 63, 20})
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
