// Reading a 10-minute session: markers at 100 Hz x 30 channels (10 markers),
// prosthesis at 100 Hz, CoP at 65 Hz, events (issue 2: must take < 0.2 s);
// and a CSV header of up to 65536 columns (issue 20: linear).
//
//   build/bench/datasets_read_bench --benchmark_min_time=2
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "datasets/atomic_file.h"
#include "datasets/csv_table.h"
#include "datasets/example_session.h"
#include "datasets/session_io.h"

namespace ankletune::datasets {
namespace {

namespace fs = std::filesystem;

constexpr double kDuration_s = 600.0;
constexpr size_t kExtraMarkers = 2;  // 8 roles + 2 = 10 markers = 30 channels

// The generated session, written once per process and removed at exit.
class BenchSession {
 public:
  BenchSession()
      : dir_(fs::temp_directory_path() /
             ("ankletune_read_bench_" + std::to_string(::getpid()))) {
    ExampleSessionOptions o;
    o.duration_s = kDuration_s;
    o.extra_markers = kExtraMarkers;
    WriteSession(dir_, MakeExampleSession(o));
  }
  ~BenchSession() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

const BenchSession& Session10Min() {
  static const BenchSession session;
  return session;
}

void BM_ReadSession(benchmark::State& state) {
  const fs::path dir = Session10Min().dir();
  size_t bytes = 0;
  for (const auto& e : fs::directory_iterator(dir)) bytes += static_cast<size_t>(e.file_size());
  for (auto _ : state) {
    Session s = ReadSession(dir);
    benchmark::DoNotOptimize(s.markers.markers.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
  state.counters["marker_frames"] = kDuration_s * 100.0 + 1.0;
}
// A header of N columns, then every column looked up by name (as the
// session readers do): linear in N since the header is indexed (issue 20;
// 40 000 columns took 2 s before, quadratic). The reader refuses more than
// CsvReadOptions::max_columns = 65536.
void BM_ParseWideHeader(benchmark::State& state) {
  const size_t n = static_cast<size_t>(state.range(0));
  std::string text;
  for (size_t i = 0; i < n; ++i) text += (i ? ",c" : "c") + std::to_string(i);
  text += "\n";
  for (auto _ : state) {
    const CsvTable t = ParseCsv(text, "wide.csv");
    int sum = 0;
    for (const auto& h : t.header) sum += t.ColumnIndex(h);
    benchmark::DoNotOptimize(sum);
  }
  state.SetComplexityN(static_cast<int64_t>(n));
}
BENCHMARK(BM_ParseWideHeader)->RangeMultiplier(4)->Range(1024, 65536)->Complexity(benchmark::oN)
    ->Unit(benchmark::kMillisecond);

BENCHMARK(BM_ReadSession)->Unit(benchmark::kMillisecond);

void BM_ReadMarkersCsvTable(benchmark::State& state) {
  const fs::path file = Session10Min().dir() / "markers.csv";
  const auto bytes = fs::file_size(file);
  for (auto _ : state) {
    CsvTable t = ReadCsv(file);
    benchmark::DoNotOptimize(t.columns.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes));
}
BENCHMARK(BM_ReadMarkersCsvTable)->Unit(benchmark::kMillisecond);

void BM_ParseMarkersCsvInMemory(benchmark::State& state) {
  const std::string text = ReadFile(Session10Min().dir() / "markers.csv");
  for (auto _ : state) {
    CsvTable t = ParseCsv(text, "markers.csv");
    benchmark::DoNotOptimize(t.columns.data());
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseMarkersCsvInMemory)->Unit(benchmark::kMillisecond);

void BM_WriteSession(benchmark::State& state) {
  ExampleSessionOptions o;
  o.duration_s = kDuration_s;
  o.extra_markers = kExtraMarkers;
  const Session s = MakeExampleSession(o);
  const fs::path dir = Session10Min().dir().string() + "_write";
  for (auto _ : state) WriteSession(dir, s);
  std::error_code ec;
  fs::remove_all(dir, ec);
}
BENCHMARK(BM_WriteSession)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ankletune::datasets

BENCHMARK_MAIN();
