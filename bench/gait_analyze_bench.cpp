// Speed of the gait analysis of one 200-stride session (issue 5: <= 0.5 s).
// The session comes from the kinematic generator (datasets/synth), built
// once outside the timed loop; each iteration runs the whole gait side of
// `ankletune analyze`: preprocessing (all filters), events by the chosen
// method plus the agreement with the two others, strides, mean curves,
// phase portraits and the analysis.json document (stability measures off:
// they are issue 6's and measured apart below). The quasi-stiffness
// estimator lives in ident/ (not linked here), so it is not included.
#include <benchmark/benchmark.h>

#include <nlohmann/json.hpp>

#include "bench/bench_sessions.h"
#include "gait/analysis.h"

namespace {

using namespace ankletune;

using bench::Session200;

// Issue 5's figure: everything but the stability measures (issue 6).
void BM_AnalyzeSession200Strides(benchmark::State& state) {
  const datasets::Session& s = Session200();
  gait::AnalysisOptions o;
  o.stability = false;
  for (auto _ : state) {
    nlohmann::json j = gait::AnalyzeSession(s, o);
    benchmark::DoNotOptimize(j);
  }
}
BENCHMARK(BM_AnalyzeSession200Strides)->Unit(benchmark::kMillisecond);

// For reference: the same with com / mos / Lyapunov appended.
void BM_AnalyzeSession200StridesWithStability(benchmark::State& state) {
  const datasets::Session& s = Session200();
  gait::AnalysisOptions o;
  for (auto _ : state) {
    nlohmann::json j = gait::AnalyzeSession(s, o);
    benchmark::DoNotOptimize(j);
  }
}
BENCHMARK(BM_AnalyzeSession200StridesWithStability)->Unit(benchmark::kMillisecond)->Iterations(2);

void BM_Preprocess200Strides(benchmark::State& state) {
  const datasets::Session& s = Session200();
  for (auto _ : state) {
    gait::PreprocessedSession p = gait::Preprocess(s);
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_Preprocess200Strides)->Unit(benchmark::kMillisecond);

void BM_DetectEvents200Strides(benchmark::State& state) {
  const gait::PreprocessedSession p = gait::Preprocess(Session200());
  const auto method = static_cast<gait::EventMethod>(state.range(0));
  for (auto _ : state) {
    gait::GaitEvents e = gait::DetectEvents(p, method);
    benchmark::DoNotOptimize(e);
  }
  state.SetLabel(gait::ToString(method));
}
BENCHMARK(BM_DetectEvents200Strides)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
