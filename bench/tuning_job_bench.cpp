// Tuning job cost: the optimiser's own overhead (40 evaluations of a cheap
// synthetic cost: model fits and Ipopt sub-problems) and one simulated
// rollout (sim::Simulate + the gait analysis) at the job's stride count.
// The paper-scale job (1 subject, 2 compliant terrains, 3 variables) costs
//   terrains × (evaluations + 5 settings re-measured) × seeds × rollout / threads
// plus the overhead, which BENCHMARKS.md works out from these figures.
#include <benchmark/benchmark.h>

#include <string>

#include "tuning/sim_rollout.h"
#include "tuning/synthetic_cost.h"
#include "tuning/trust_region.h"
#include "tuning/tune_job.h"

namespace {

using namespace ankletune::tuning;

void BM_TrustRegion40Evaluations(benchmark::State& state) {
  ParameterSpace s;
  s.names = {"K_d_nm_per_deg", "K", "B_d_nms_per_deg"};
  s.lower = {5.0, 0.0, 0.0};
  s.upper = {25.0, 1.0, 0.05};
  s.start = {15.0, 0.45, 0.0};
  SyntheticCostOptions o;
  o.optimum = {18.3, 0.62, 0.021};
  o.range = {20.0, 1.0, 0.05};
  o.curvature = {4.0, 3.0, 2.0};
  o.noise_sd = 0.002;
  const CostFunction cost = MakeSyntheticCost(o);
  TrustRegionOptions options;
  options.max_evaluations = 40;
  for (auto _ : state) {
    EvaluationStore store;
    benchmark::DoNotOptimize(MinimizeNoisyCost(s, cost, {1}, {}, options, &store));
  }
}
BENCHMARK(BM_TrustRegion40Evaluations)->Unit(benchmark::kMillisecond);

// One rollout of `strides` strides on 25 kN/m with the AC at K_d = 15.
void BM_SimulatedRollout(benchmark::State& state) {
  TuneJob job;
  job.strides = static_cast<int>(state.range(0));
  const RolloutFunction rollout = MakeSimulatedRollout(job);
  ControllerSetting s;
  s.k_d_nm_per_deg = 15.0;
  double fell = 0.0;
  for (auto _ : state) {
    const GaitMetrics m = rollout(s, "25", 1000);
    fell = m.count("fell") ? m.at("fell") : 0.0;
    benchmark::DoNotOptimize(m);
  }
  state.counters["fell"] = fell;
}
BENCHMARK(BM_SimulatedRollout)->Arg(60)->Arg(200)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();
