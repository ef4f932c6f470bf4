// The thin layer between the report and Debian's gnuplot: a Figure is data
// blocks plus gnuplot plot commands; this file writes each figure's script
// for the SVG and the pngcairo terminals and runs gnuplot once for a batch,
// checking its exit status and returning its stderr on failure. No plotting
// is done here: gnuplot draws everything.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace ankletune::reports {

struct Figure {
  std::string name;      // file stem: <name>.svg, <name>.png
  std::string caption;
  // Data files written next to the script: file name -> whitespace table.
  std::map<std::string, std::string> data;
  // gnuplot commands after the terminal/output lines (set ..., plot ...).
  std::string commands;
  // gnuplot's enhanced text (λ_S as a subscript); false draws every label
  // exactly as written (the Plot figures, reports/plot.h).
  bool enhanced = true;
  int width_px = 720;
  int height_px = 460;
};

enum class Terminal { kSvg, kPng };

// The complete script drawing `figure` to `output` with `terminal`.
std::string GnuplotScript(const Figure& figure, Terminal terminal, const std::string& output);

// Quotes a string for a gnuplot single-quoted literal.
std::string GnuplotQuote(const std::string& text);

// Writes data files and scripts for every figure into `dir` and runs one
// gnuplot process over all of them, producing <dir>/<name>.svg and .png.
// Throws std::runtime_error with gnuplot's stderr if it fails or is absent.
void RenderFigures(const std::vector<Figure>& figures, const std::filesystem::path& dir,
                   const std::string& gnuplot = "gnuplot");

}  // namespace ankletune::reports
