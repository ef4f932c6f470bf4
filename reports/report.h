// `ankletune report`: figures (through gnuplot, reports/gnuplot.h) and the
// paper's tables (reports/tables.h) for a set of result directories,
// written as DIR/report.html (self-contained: SVG inline, PNG as data URIs,
// no network), DIR/report.md and DIR/figures/<name>.{svg,png}, all through
// one AtomicDirectory. Figures follow the paper's layout and colours
// (reports/paper_style.h): Δλ and MOS panels (comparison_figures.h),
// moment-angle overlays per terrain and divergence panels per terrain
// (trial_figures.h), tuning history and landscape per terrain
// (tuning_figures.h), LUT maps (lut_figures.h). Every figure but the LUT
// grids is a Plot (plot.h) whose manifest <name>.plot.json sits beside its
// data. Tables: the comparison's, λ against the embedding dimension, tuning
// optimum and costs per terrain, and the stride rule of every input (a note
// when inputs disagree). A figure whose inputs are missing is skipped with a
// note.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "reports/gnuplot.h"
#include "reports/result_set.h"

namespace ankletune::reports {

struct ReportOptions {
  double alpha = 0.01;            // * = p < alpha (paper: 0.01)
  std::string gnuplot = "gnuplot";
  std::string title = "ankletune report";
  bool IsValid(std::string* error) const;
};

struct ReportContent {
  std::vector<Figure> figures;
  std::vector<std::string> notes;       // skipped figures and why
  std::string markdown;                 // tables (report.md)
  std::string tables_html;
};

// Colour of a controller key (paper_style.h PaperColour), stable across
// figures: the paper's five, then one fixed list in the order of `all`.
std::string ControllerColour(const std::string& controller, const std::vector<std::string>& all);

// Figures and tables for the results (no files written).
ReportContent BuildReport(const std::vector<ResultDir>& results, const ReportOptions& options = {});

// Builds and writes the report into `out` (replaced atomically) and returns
// what it holds: the figures drawn and every note (skipped inputs, figures
// gnuplot could not draw). Throws datasets::InputError for bad options,
// std::runtime_error if gnuplot can draw none of the figures.
ReportContent WriteReport(const std::vector<ResultDir>& results, const std::filesystem::path& out,
                 const ReportOptions& options = {});

}  // namespace ankletune::reports
