// Report generation for a large study (24 trials: 4 subjects x (TC + 5 AC
// settings), comparison + one analysis + LUT + tuning), timed separately
// from a headless chromium load of the resulting report.html.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "reports/report.h"
#include "reports/result_set.h"
#include "tests/reports/report_fixture.h"

namespace {

namespace fs = std::filesystem;

const std::vector<ankletune::reports::ResultDir>& Inputs() {
  static const std::vector<ankletune::reports::ResultDir> inputs = [] {
    const fs::path root = fs::temp_directory_path() / "ankletune_reports_bench";
    fs::remove_all(root);
    fs::create_directories(root);
    namespace t = ankletune::reports::testing;
    std::vector<ankletune::reports::ResultDir> v;
    v.push_back(ankletune::reports::DetectResults(t::WriteAnalysisDir(root, 175)));
    v.push_back(ankletune::reports::DetectResults(t::WriteComparisonDir(root, 4, 5, 60)));
    return v;
  }();
  return inputs;
}

void BM_ReportGeneration24Trials(benchmark::State& state) {
  const auto& in = Inputs();
  const fs::path out = fs::temp_directory_path() / "ankletune_reports_bench_out";
  for (auto _ : state) ankletune::reports::WriteReport(in, out);
}
BENCHMARK(BM_ReportGeneration24Trials)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_ChromiumLoad24Trials(benchmark::State& state) {
  if (!fs::exists("/usr/bin/chromium")) {
    state.SkipWithError("no /usr/bin/chromium");
    return;
  }
  const fs::path out = fs::temp_directory_path() / "ankletune_reports_bench_out";
  ankletune::reports::WriteReport(Inputs(), out);
  const fs::path profile = fs::temp_directory_path() / "ankletune_reports_bench_profile";
  const std::string cmd =
      "/usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync --user-data-dir=" +
      profile.string() + " --dump-dom file://" + (out / "report.html").string() + " > /dev/null 2>&1";
  for (auto _ : state) {
    fs::remove_all(profile);
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("chromium failed");
  }
}
BENCHMARK(BM_ChromiumLoad24Trials)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
