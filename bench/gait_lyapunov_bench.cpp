// Speed of the maximum-Lyapunov-exponent chain (issue 6 targets):
//   BM_Series15000   one 15 000-point series (150 strides × 100 samples)
//                    through ComputeLyapunov: AMI delay + FNN fractions for
//                    d = 1…5 + Rosenstein divergence at d = 5 tracked 10
//                    strides, λ_S and λ_L; target ≤ 50 ms on one core.
//   BM_Trial         a whole trial: 3 directions × 25 windows of 150 strides
//                    out of 175, τ and d chosen once per trial and direction
//                    (the default), 1 or 2 threads; target ≤ 2 s.
// Also the parts alone, to see where the time goes.
#include <benchmark/benchmark.h>

#include <vector>

#include "gait/ami.h"
#include "gait/fnn.h"
#include "gait/lyapunov.h"
#include "gait/rosenstein.h"
#include "tests/gait/stability_signals.h"

namespace {

using namespace ankletune::gait;

const std::vector<double>& Series(int direction, size_t strides) {
  static std::vector<double> cache[3][2];
  std::vector<double>& s = cache[direction][strides == 150 ? 0 : 1];
  if (s.empty()) {
    static const std::vector<double> harmonics[3] = {
        {0.08, 0.01, 0.025, 0.004}, {0.01, 0.10, 0.01, 0.035}, {0.005, 0.12, 0.005, 0.03}};
    s = testing::GaitLikeVelocity(strides, 100, harmonics[direction], 0.02, 0.002,
                                  static_cast<unsigned>(10 + direction));
  }
  return s;
}

void BM_Series15000(benchmark::State& state) {
  // Through ComputeLyapunov, as `ankletune lyapunov` runs it: τ from AMI,
  // FNN fractions for d = 1 … 5 (the threshold set so that d = 5 is the
  // choice: fractions 0.99, 0.32, 0.017, 0.0012, 0 on this series), the
  // divergence at d = 5 tracked 10 strides, λ_S and λ_L.
  const std::vector<double>& x = Series(1, 150);
  LyapunovOptions o;
  o.fnn.max_dim = 5;
  o.fnn.threshold = 0.0005;
  for (auto _ : state) {
    const LyapunovResult r = ComputeLyapunov(x, o);
    if (r.dim != 5 || r.fnn_fraction.size() != 5) {
      state.SkipWithError("FNN did not choose d = 5");
      break;
    }
    benchmark::DoNotOptimize(r.lambda_s + r.lambda_l);
  }
}
BENCHMARK(BM_Series15000)->Unit(benchmark::kMillisecond);

void BM_Ami15000(benchmark::State& state) {
  const std::vector<double>& x = Series(1, 150);
  for (auto _ : state) benchmark::DoNotOptimize(FirstMinimumDelay(x, AmiOptions{}).delay);
}
BENCHMARK(BM_Ami15000)->Unit(benchmark::kMillisecond);

void BM_Fnn15000(benchmark::State& state) {
  const std::vector<double>& x = Series(1, 150);
  FnnOptions fnn;
  fnn.max_dim = static_cast<size_t>(state.range(0));
  fnn.stop_at_threshold = false;
  fnn.threshold = 0.999;  // only so that d = 1 alone is accepted
  for (auto _ : state) benchmark::DoNotOptimize(FalseNearestNeighbours(x, 10, fnn).dim);
}
BENCHMARK(BM_Fnn15000)->DenseRange(1, 5)->Unit(benchmark::kMillisecond);

void BM_Divergence15000(benchmark::State& state) {
  const std::vector<double>& x = Series(1, 150);
  DivergenceOptions o;
  o.dim = 5;
  o.delay = 10;
  for (auto _ : state) benchmark::DoNotOptimize(RosensteinDivergence(x, o).n_pairs);
}
BENCHMARK(BM_Divergence15000)->Unit(benchmark::kMillisecond);

void BM_Trial(benchmark::State& state) {
  LyapunovOptions o;
  WindowOptions w;
  w.threads = static_cast<unsigned>(state.range(0));
  for (auto _ : state) {
    double sum = 0.0;
    for (int dir = 0; dir < 3; ++dir) {
      const WindowedLyapunov r = ComputeWindowedLyapunov(Series(dir, 175), 175, o, w);
      sum += r.lambda_s.mean + r.lambda_l.mean;
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_Trial)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
