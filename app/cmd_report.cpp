// `ankletune report RESULT_DIR... --out DIR [--alpha A] [--title T]`: the
// paper's figures and tables for analysis, comparison, LUT-fit and tuning
// results (reports/report.h). Writes DIR/report.html (self-contained),
// DIR/report.md and DIR/figures/ through an AtomicDirectory.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "app/command.h"
#include "datasets/output_guard.h"
#include "reports/report.h"
#include "reports/result_set.h"

namespace ankletune::app {
namespace {

struct ReportArgs {
  std::vector<std::string> dirs;
  std::string out;
  reports::ReportOptions options;
  bool force = false;
};

void Run(const ReportArgs& a) {
  datasets::OutputGuard guard(a.force);
  for (const auto& d : a.dirs) guard.Input(d, "result directory");
  guard.OutputDirectory("--out", a.out).Check();
  std::vector<reports::ResultDir> results;
  for (const auto& d : a.dirs) results.push_back(reports::DetectResults(d));
  const reports::ReportContent c = reports::WriteReport(results, a.out, a.options);
  std::printf("wrote %s/report.html, report.md, figures/ (%zu figures, %zu notes)\n", a.out.c_str(),
              c.figures.size(), c.notes.size());
  // Skipped figures are not errors, but a job log should show them.
  for (const auto& n : c.notes) std::printf("note: %s\n", n.c_str());
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* cmd = root.add_subcommand("report", "HTML/Markdown report with the paper's figures and tables");
  cmd->add_option("results", args->dirs, "result directories (analyze, compare, fit-lut, tune outputs)")->required();
  cmd->add_option("--out", args->out, "output directory (replaced atomically; refused if it holds files no ankletune command wrote, unless --force)")->required();
  cmd->add_option("--alpha", args->options.alpha, "significance level for the asterisk (default 0.01)");
  cmd->add_option("--title", args->options.title, "report title");
  cmd->add_flag("--force", args->force, "replace an existing output directory even if it holds files no ankletune command wrote");
  cmd->callback([args] { Run(*args); });
}

static CommandRegistrar reg("report", &Setup);

}  // namespace
}  // namespace ankletune::app
