#include "reports/gnuplot.h"

#include <cstdlib>
#include <stdexcept>
#include <sys/wait.h>

#include "datasets/atomic_file.h"

namespace ankletune::reports {

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "''";  // gnuplot doubles a quote inside '...'
    else if (c != '\n') out += c;
  }
  return out + "'";
}

std::string GnuplotScript(const Figure& figure, Terminal terminal, const std::string& output) {
  std::string s;
  const std::string size = std::to_string(figure.width_px) + "," + std::to_string(figure.height_px) +
                           (figure.enhanced ? " enhanced" : " noenhanced");
  if (terminal == Terminal::kSvg) {
    s += "set terminal svg size " + size + " font 'sans,11' background rgb 'white'\n";
  } else {
    s += "set terminal pngcairo size " + size + " font 'sans,10' background rgb 'white'\n";
  }
  s += "set output " + GnuplotQuote(output) + "\n";
  s += "set encoding utf8\nset key noautotitle\nset grid lc rgb '#dddddd'\n";
  s += figure.commands;
  if (figure.commands.empty() || figure.commands.back() != '\n') s += "\n";
  s += "unset output\nreset\n";
  return s;
}

namespace {
std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}
}  // namespace

void RenderFigures(const std::vector<Figure>& figures, const std::filesystem::path& dir,
                   const std::string& gnuplot) {
  if (figures.empty()) return;
  std::string all;
  for (const Figure& f : figures) {
    for (const auto& [file, content] : f.data) datasets::WriteFileAtomic(dir / file, content);
    all += GnuplotScript(f, Terminal::kSvg, f.name + ".svg");
    all += GnuplotScript(f, Terminal::kPng, f.name + ".png");
  }
  const std::filesystem::path script = dir / "figures.gp";
  const std::filesystem::path err = dir / "gnuplot.stderr";
  datasets::WriteFileAtomic(script, all);
  const std::string cmd = "cd " + ShellQuote(dir.string()) + " && " + ShellQuote(gnuplot) +
                          " figures.gp 2> gnuplot.stderr";
  const int status = std::system(cmd.c_str());
  std::string stderr_text;
  if (std::filesystem::exists(err)) stderr_text = datasets::ReadFile(err);
  std::filesystem::remove(err);
  if (status == -1 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("gnuplot failed (exit status " +
                             std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) +
                             ") on " + script.string() + ": " + stderr_text);
  }
  for (const Figure& f : figures) {
    for (const char* ext : {".svg", ".png"}) {
      if (!std::filesystem::exists(dir / (f.name + ext)) || std::filesystem::file_size(dir / (f.name + ext)) == 0) {
        throw std::runtime_error("gnuplot wrote no " + f.name + ext + ": " + stderr_text);
      }
    }
  }
}

}  // namespace ankletune::reports
