// Scheduling overhead of MPI rollout tasks: rank 0 hands out N tasks of a
// fixed 50 ms (a sleep: the synthetic cost's delay, so oversubscribed ranks
// do not compete for the cores) to the other ranks through the job's own
// pool (tuning/mpi_pool.h), one Run of all N tasks per iteration.
//   efficiency = N · 50 ms / (workers · wall)
//   overhead per task = (workers · wall − N · 50 ms) / N
// and the sched_ counters the same with the tasks' measured durations in
// place of N · 50 ms (a loaded machine's sleeps overrun).
// Run under mpirun (rank 0 benchmarks, the others serve):
//   mpirun --allow-run-as-root --oversubscribe -n R build/bench/tuning_mpi_pool_bench
// Without mpirun (1 rank) it measures the thread pool at 4 threads instead.
#include <benchmark/benchmark.h>

#include <chrono>
#include <memory>
#include <thread>
#include <vector>

#include "tuning/mpi_pool.h"
#include "tuning/rollout_pool.h"

namespace {

using namespace ankletune::tuning;

constexpr double kTaskS = 0.050;

// Reports how long the task really took: on a loaded machine a 50 ms sleep
// oversleeps, which is the machine's, not the scheduler's, overhead.
GaitMetrics Sleep50ms(const ControllerSetting&, const std::string&, uint64_t seed) {
  const auto t0 = std::chrono::steady_clock::now();
  std::this_thread::sleep_for(std::chrono::duration<double>(kTaskS));
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {{"seed", static_cast<double>(seed)}, {"task_s", took}};
}

RolloutPool* g_pool = nullptr;

void BM_RolloutTasks50ms(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  std::vector<RolloutTask> tasks(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) tasks[static_cast<size_t>(i)].seed = static_cast<uint64_t>(i);
  double wall = 0.0, busy = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    size_t done = 0;
    g_pool->Run(tasks, [&](size_t, const RolloutOutcome& o) {
      ++done;
      busy += o.metrics.at("task_s");
    });
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    benchmark::DoNotOptimize(done);
  }
  wall /= static_cast<double>(state.iterations());
  busy /= static_cast<double>(state.iterations());
  const int w = g_pool->width();
  state.counters["workers"] = w;
  state.counters["efficiency_pct"] = 100.0 * n * kTaskS / (w * wall);
  state.counters["overhead_per_task_ms"] = 1e3 * (w * wall - n * kTaskS) / n;
  // The same without the tasks' own oversleep: what the pool adds.
  state.counters["sched_efficiency_pct"] = 100.0 * busy / (w * wall);
  state.counters["sched_overhead_per_task_ms"] = 1e3 * (w * wall - busy) / n;
}
BENCHMARK(BM_RolloutTasks50ms)->Arg(1000)->Unit(benchmark::kMillisecond)->Iterations(1)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  MpiSession mpi(LaunchedByMpiLauncher());
  if (mpi.active() && mpi.rank() > 0) {
    ServeRollouts(Sleep50ms);
    return 0;
  }
  std::unique_ptr<RolloutPool> pool =
      mpi.active() && mpi.size() > 1 ? MakeMpiPool() : MakeThreadPool(Sleep50ms, 4);
  g_pool = pool.get();
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  mpi.StopWorkers();
  return 0;
}
