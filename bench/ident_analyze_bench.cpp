// `ankletune analyze` as the command runs it on one 200-stride session: the
// gait analysis with ident's quasi-stiffness estimator (local robust fits
// per 1 % of stance, 200 bootstrap resamples over strides), without and with
// the stability measures. Target (issue 5): ≤ 0.5 s without stability.
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "bench/bench_sessions.h"
#include "gait/analysis.h"
#include "ident/quasi_stiffness.h"

namespace {

using namespace ankletune;

using bench::Session200;

void BM_AnalyzeWithQuasiStiffness(benchmark::State& state) {
  const datasets::Session& s = Session200();
  gait::AnalysisOptions o;
  o.stability = state.range(0) != 0;
  o.quasi_stiffness = ident::MakeQuasiStiffnessEstimator();
  for (auto _ : state) {
    nlohmann::json j = gait::AnalyzeSession(s, o);
    benchmark::DoNotOptimize(j);
  }
}
BENCHMARK(BM_AnalyzeWithQuasiStiffness)->Arg(0)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AnalyzeWithQuasiStiffness)->Arg(1)->Unit(benchmark::kMillisecond)->Iterations(2);

}  // namespace

BENCHMARK_MAIN();
