#include "reports/gnuplot.h"

#include <filesystem>
#include <regex>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "datasets/atomic_file.h"

namespace ankletune::reports {
namespace {

std::filesystem::path Fresh(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("ankletune_reports_gp_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

Figure Parabola() {
  Figure f;
  f.name = "parabola";
  std::string d;
  for (int i = -5; i <= 5; ++i) d += std::to_string(i) + " " + std::to_string(i * i) + "\n";
  f.data["parabola.dat"] = d;
  f.commands = "set xlabel 'x'\nplot 'parabola.dat' w l lw 2 lc rgb '#0072b2'\n";
  return f;
}

TEST(GnuplotScript, TerminalOutputAndQuoting) {
  const Figure f = Parabola();
  const std::string svg = GnuplotScript(f, Terminal::kSvg, "it's.svg");
  EXPECT_EQ(svg.rfind("set terminal svg size 720,460", 0), 0u) << svg;
  EXPECT_NE(svg.find("set output 'it''s.svg'\n"), std::string::npos);
  EXPECT_NE(svg.find(f.commands), std::string::npos);
  EXPECT_NE(svg.find("unset output\nreset\n"), std::string::npos);
  const std::string png = GnuplotScript(f, Terminal::kPng, "a.png");
  EXPECT_EQ(png.rfind("set terminal pngcairo size 720,460", 0), 0u);
  EXPECT_EQ(GnuplotQuote("a'b\nc"), "'a''bc'");
}

bool HaveGnuplot() { return std::system("gnuplot -V > /dev/null 2>&1") == 0; }

TEST(RenderFigures, SvgHasPlottedPathAndPngSignature) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed (scripts/setup installs gnuplot-nox)";
  const auto d = Fresh("ok");
  RenderFigures({Parabola()}, d);
  const std::string svg = datasets::ReadFile(d / "parabola.svg");
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  // The curve: one path with the 11 data points (10 line segments) or more.
  EXPECT_TRUE(std::regex_search(svg, std::regex("<path[^>]*d=['\"]M[^'\"]*L")));
  const std::string png = datasets::ReadFile(d / "parabola.png");
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

TEST(RenderFigures, GnuplotErrorIsReportedWithItsStderr) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  Figure bad = Parabola();
  bad.commands = "plot 'parabola.dat' with nosuchstyle\n";
  try {
    RenderFigures({bad}, Fresh("bad"));
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("gnuplot failed"), std::string::npos) << m;
    EXPECT_NE(m.find("figures.gp"), std::string::npos) << m;
    EXPECT_NE(m.find("line"), std::string::npos) << m;  // gnuplot names the script line
  }
  EXPECT_THROW(RenderFigures({Parabola()}, Fresh("missing"), "/nonexistent/gnuplot"), std::runtime_error);
}

}  // namespace
}  // namespace ankletune::reports
