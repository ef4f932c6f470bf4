// Speed of reading and importing the real C3D recordings (issue: importing
// the 3.6 MB treadmill C3D in <= 0.1 s). Skips with a message when
// ../shared/realdata is absent.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>

#include "datasets/atomic_file.h"
#include "datasets/c3d_reader.h"
#include "datasets/column_map.h"
#include "datasets/force_plate.h"
#include "datasets/import.h"

namespace {

namespace ds = ankletune::datasets;

std::filesystem::path Real(const char* name) {
  return std::filesystem::path(ANKLETUNE_REALDATA_DIR) / name;
}

// Parse only (bytes already in memory).
void BM_ParseTreadmillC3d(benchmark::State& state) {
  const auto path = Real("gaitalytics_treadmill_events.c3d");
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("real recording absent");
    return;
  }
  const std::string bytes = ds::ReadFile(path);
  for (auto _ : state) {
    auto f = ds::c3d::ParseC3d(bytes, path.string());
    benchmark::DoNotOptimize(f.points.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(bytes.size()));
}
BENCHMARK(BM_ParseTreadmillC3d)->Unit(benchmark::kMillisecond);

// The whole import: read the file, parse, force plates, axes detection,
// contact assignment, events -> Session in memory.
void BM_ImportTreadmillC3d(benchmark::State& state) {
  const auto path = Real("gaitalytics_treadmill_events.c3d");
  const auto map_path = std::filesystem::path(ANKLETUNE_SOURCE_DIR) /
                        "datasets/example/maps/gaitalytics_treadmill.toml";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("real recording absent");
    return;
  }
  const ds::ImportMap map = ds::ReadImportMap(map_path);
  for (auto _ : state) {
    ds::ImportReport report;
    auto s = ds::ImportRecording(path, map, &report);
    benchmark::DoNotOptimize(s.cop.left.force_vt_n.data());
  }
}
BENCHMARK(BM_ImportTreadmillC3d)->Unit(benchmark::kMillisecond);

void BM_ImportMooreCsv(benchmark::State& state) {
  const auto path = Real("moore2013_UnpertPre_data.csv");
  const auto map_path = std::filesystem::path(ANKLETUNE_SOURCE_DIR) /
                        "datasets/example/maps/moore2013_treadmill.toml";
  if (!std::filesystem::exists(path)) {
    state.SkipWithError("real recording absent");
    return;
  }
  const ds::ImportMap map = ds::ReadImportMap(map_path);
  for (auto _ : state) {
    auto s = ds::ImportRecording(path, map);
    benchmark::DoNotOptimize(s.markers.time_s.data());
  }
}
BENCHMARK(BM_ImportMooreCsv)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
