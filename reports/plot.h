// What a report figure plots, as plain data (Plot: panels of series with
// their axes), and the one writer that turns it into gnuplot commands and a
// manifest. The figure builders (comparison_figures.h, trial_figures.h,
// tuning_figures.h) compute a Plot from the result JSON; Render() draws it
// and writes, beside the gnuplot data, <name>.plot.json: every panel's
// title, axis labels and ranges, category tick labels, legend entries and
// each series' values, so a test (or a reader) can check the figure against
// what it was meant to show without parsing an image.
//
// Axis ranges are set explicitly (FitRanges), never left to gnuplot: each
// panel's y range covers every plotted value with its error bar, padded by
// 8 % of the span; a log axis is used only when asked and every value is
// positive, with ticks at 1-2-5 steps inside the range.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "reports/gnuplot.h"

namespace ankletune::reports {

enum class SeriesStyle {
  kLine,           // x, y joined; dash 1 solid, 2 dashed, 3 dotted
  kPoints,         // x, y markers (point_type)
  kErrorPoints,    // markers with vertical error bars y ± err
  kBars,           // boxes of width bar_width centred at x, with ± err bars when err is given
  kBand,           // filled band between lo and hi over x
  kSteps,          // staircase (best so far)
  kPalettePoints,  // markers coloured by z on the panel's colour bar
  kStars,          // "*" text at (x, y)
};

struct Series {
  std::string label;   // legend entry; empty = not in the legend
  std::string colour = "#000000";
  SeriesStyle style = SeriesStyle::kLine;
  int dash = 1;
  int point_type = 7;  // gnuplot pt: 7 circle, 5 square, 13 diamond, 9 triangle
  double point_size = 1.2;
  double line_width = 2.0;
  double bar_width = 0.15;
  std::vector<double> x, y;
  std::vector<double> err;     // kErrorPoints, kBars: ± half-length
  std::vector<double> lo, hi;  // kBand
  std::vector<double> z;       // kPalettePoints
  // A line derived from the data (a fit, a target such as K_d), not data.
  bool reference = false;
  // Line and band series with many points may break into segments: a NaN y
  // ends one (a blank line in the data).
};

struct Panel {
  std::string title, xlabel, ylabel;
  // Category axis: tick labels at x positions (0, 1, ...); empty = numeric.
  std::vector<std::pair<std::string, double>> xtics;
  double xmin = 0, xmax = 1, ymin = 0, ymax = 1;  // set by FitRanges
  bool x_fixed = false;                           // keep xmin/xmax as given
  bool y_include_zero = false;
  bool log_y = false;
  bool zero_line = false;
  std::vector<double> vertical_lines;  // dashed vertical markers (e.g. the optimum)
  std::string vertical_label;          // their legend entry
  std::string key = "top right";       // gnuplot key position; "" = no key
  // Colour bar (kPalettePoints): label and range; ticks are numbered.
  std::string cblabel;
  double cbmin = 0, cbmax = 1;
  bool colour_box = true;  // false: same palette, the bar drawn by another panel
  std::vector<Series> series;
};

// A key above all panels of a multiplot, entries side by side.
inline constexpr const char* kSharedKey = "at screen 0.5,0.995 center top horizontal maxrows 2 width 1";

struct Plot {
  std::string name, caption;
  int rows = 1, cols = 1;
  std::string title;  // over all panels
  int width_px = 720, height_px = 460;
  // Multiplot: the panels' top edge (screen fraction); room above it holds
  // a shared key (Panel::key = kSharedKey on one panel).
  double top_margin = 0.9;
  std::vector<Panel> panels;
};

// Sets every panel's ranges from its series (see the header comment).
void FitRanges(Plot* plot);

// The manifest (<name>.plot.json): {name, caption, rows, cols, panels[{title,
// xlabel, ylabel, log_y, x_range, y_range, xtic_labels, legend, series[{label,
// style, colour, x, y, err}]}]}.
nlohmann::json PlotManifest(const Plot& plot);

// FitRanges + gnuplot commands + data files + the manifest as a data file.
Figure Render(Plot plot);

// 1-2-5 ticks (…, 1, 2, 5, 10, 20, …) inside [lo, hi] (lo > 0), at least two:
// when fewer fall inside, the range ends are added.
std::vector<double> LogTicks(double lo, double hi);

}  // namespace ankletune::reports
