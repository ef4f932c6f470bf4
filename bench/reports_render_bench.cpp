// Report generation for a large study (24 trials: 4 subjects x (TC + 5 AC
// settings) in one comparison, plus one 175-stride analysis with its
// divergence curves), timed separately from a headless chromium load of the
// resulting report.html; the page's own load time (navigation start to load
// event, from the report's script) is the page_load_ms counter, and a blank
// page gives the browser start-up floor.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "datasets/atomic_file.h"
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

void ChromiumLoad(benchmark::State& state, const fs::path& html) {
  if (!fs::exists("/usr/bin/chromium")) {
    state.SkipWithError("no /usr/bin/chromium");
    return;
  }
  const fs::path profile = fs::temp_directory_path() / "ankletune_reports_bench_profile";
  const fs::path dom = fs::temp_directory_path() / "ankletune_reports_bench_dom.html";
  const std::string cmd =
      "/usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync --user-data-dir=" +
      profile.string() + " --dump-dom file://" + html.string() + " > " + dom.string() + " 2>/dev/null";
  double page_ms = 0.0;
  int pages = 0;
  for (auto _ : state) {
    fs::remove_all(profile);
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("chromium failed");
    // The report's script records navigation start to load event.
    std::smatch m;
    const std::string d = ankletune::datasets::ReadFile(dom);
    if (std::regex_search(d, m, std::regex("data-load-ms=\"(\\d+)\""))) {
      page_ms += std::stod(m[1]);
      ++pages;
    }
  }
  state.counters["html_kB"] = static_cast<double>(fs::file_size(html)) / 1024.0;
  if (pages > 0) state.counters["page_load_ms"] = page_ms / pages;
}

void BM_ChromiumLoad24Trials(benchmark::State& state) {
  const fs::path out = fs::temp_directory_path() / "ankletune_reports_bench_out";
  ankletune::reports::WriteReport(Inputs(), out);
  ChromiumLoad(state, out / "report.html");
}
BENCHMARK(BM_ChromiumLoad24Trials)->Unit(benchmark::kMillisecond)->Iterations(3);

// The same browser run on a one-line page: its start-up, the floor under
// the figure above on this machine at this load.
void BM_ChromiumLoadBlankPage(benchmark::State& state) {
  const fs::path blank = fs::temp_directory_path() / "ankletune_reports_bench_blank.html";
  ankletune::datasets::WriteFileAtomic(blank, "<!DOCTYPE html><html><body>blank</body></html>\n");
  ChromiumLoad(state, blank);
}
BENCHMARK(BM_ChromiumLoadBlankPage)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
