// Divergence curves in the report: analysis.json files in the schema of
// gait/stability.cpp (lyapunov.<dir>.divergence with time_strides,
// mean_ln_distance, sd_ln_distance, short_fit, long_fit) written here with
// a closed-form curve, ln d(t) = 0.8 t for t < 1 stride and 0.8 + 0.05 (t - 1)
// after, whose fit lines the test knows; files without the field give a note.
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "datasets/atomic_file.h"
#include "reports/report.h"
#include "reports/result_set.h"

namespace ankletune::reports {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kShortSlope = 0.8, kLongSlope = 0.05;
constexpr double kTolerance = 1e-9;

fs::path Root() {
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path() / ("ankletune_reports_divergence_" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    return r;
  }();
  return root;
}

double Curve(double t) { return t < 1.0 ? kShortSlope * t : kShortSlope + kLongSlope * (t - 1.0); }

json Divergence(double scale) {
  json d;
  for (int i = 0; i <= 100; ++i) {
    const double t = i * 0.1;
    d["time_strides"].push_back(t);
    d["mean_ln_distance"].push_back(scale * Curve(t));
    d["sd_ln_distance"].push_back(0.1 + 0.01 * t);
  }
  // Short fit over 0..0.5 stride, long over 4..10 strides, as gait/ fits.
  d["short_fit"] = {{"from_strides", 0.0}, {"to_strides", 0.5}, {"slope", scale * kShortSlope}, {"intercept", 0.0}};
  d["long_fit"] = {{"from_strides", 4.0}, {"to_strides", 10.0}, {"slope", scale * kLongSlope},
                   {"intercept", scale * (kShortSlope - kLongSlope)}};
  return d;
}

// One trial's analysis.json; `directions` lists which carry a divergence.
fs::path WriteAnalysis(const std::string& name, const std::string& controller, double k_d, double scale,
                       const std::vector<std::string>& directions) {
  const fs::path d = Root() / name;
  fs::create_directories(d);
  json a;
  a["session"] = {{"controller", controller}, {"k_d_nm_per_deg", k_d}};
  for (const char* dir : {"ml", "ap", "vt"}) {
    a["lyapunov"][dir]["lambda_s"] = {{"mean", scale * kShortSlope}, {"sd", 0.01}};
    a["lyapunov"][dir]["lambda_l"] = {{"mean", scale * kLongSlope}, {"sd", 0.01}};
  }
  for (const auto& dir : directions) a["lyapunov"][dir]["divergence"] = Divergence(scale);
  datasets::WriteFileAtomic(d / "analysis.json", a.dump());
  return d;
}

const Figure* Find(const ReportContent& c, const std::string& stem) {
  for (const auto& f : c.figures)
    if (f.name.find(stem) != std::string::npos) return &f;
  return nullptr;
}

TEST(DivergenceFigure, CurveBandAndFitLinesPerTrialInControllerColours) {
  const std::vector<ResultDir> in = {
      DetectResults(WriteAnalysis("tc", "tibia", 5.0, 1.0, {"ml", "ap", "vt"})),
      DetectResults(WriteAnalysis("ac_15", "admittance", 15.0, 0.5, {"ml", "ap"}))};
  const ReportContent c = BuildReport(in);
  const Figure* ml = Find(c, "divergence_ml");
  const Figure* vt = Find(c, "divergence_vt");
  ASSERT_NE(ml, nullptr);
  ASSERT_NE(vt, nullptr);
  ASSERT_NE(Find(c, "divergence_ap"), nullptr);
  // One panel (the one terrain): per trial a band, a curve and two fit lines.
  const json m = json::parse(ml->data.at(ml->name + ".plot.json"));
  ASSERT_EQ(m["panels"].size(), 1u);
  std::vector<json> bands, curves, fits;
  for (const json& s : m["panels"][0]["series"]) {
    if (s["style"] == "band") bands.push_back(s);
    else if (s.value("reference", false)) fits.push_back(s);
    else curves.push_back(s);
  }
  ASSERT_EQ(bands.size(), 2u);
  ASSERT_EQ(curves.size(), 2u);
  ASSERT_EQ(fits.size(), 4u);
  const std::string tc = "#0072bd", ac = "#7e2f8e";  // the paper's TC (rigid) and AC 15
  for (int trial = 0; trial < 2; ++trial) {
    const double scale = trial == 0 ? 1.0 : 0.5;
    const json& c0 = curves[trial];
    const json& b0 = bands[trial];
    ASSERT_EQ(c0["x"].size(), 101u);
    for (size_t i = 0; i < 101; ++i) {
      const double t = c0["x"][i], sd = 0.1 + 0.01 * t;
      EXPECT_NEAR(c0["y"][i].get<double>(), scale * Curve(t), 1e-5);
      EXPECT_NEAR(b0["lo"][i].get<double>(), scale * Curve(t) - sd, 1e-5);
      EXPECT_NEAR(b0["hi"][i].get<double>(), scale * Curve(t) + sd, 1e-5);
    }
    EXPECT_EQ(c0["colour"], trial == 0 ? tc : ac);
    // Fit lines: two points each, on the closed-form line over their range.
    const json& sf = fits[2 * trial];
    const json& lf = fits[2 * trial + 1];
    EXPECT_NEAR(sf["x"][0].get<double>(), 0.0, kTolerance);
    EXPECT_NEAR(sf["x"][1].get<double>(), 0.5, kTolerance);
    EXPECT_NEAR(sf["y"][1].get<double>(), scale * kShortSlope * 0.5, 1e-6);
    EXPECT_NEAR(lf["y"][0].get<double>(), scale * Curve(4.0), 1e-6);
    EXPECT_NEAR(lf["y"][1].get<double>(), scale * Curve(10.0), 1e-6);
    EXPECT_EQ(sf["colour"], c0["colour"]);
    EXPECT_EQ(lf["colour"], c0["colour"]);
  }
  // λ in the key, as written (no enhanced-text escapes needed).
  EXPECT_EQ(curves[0]["label"], "TC rigid: λ_S = 0.800, λ_L = 0.050 /stride");
  EXPECT_EQ(curves[1]["label"], "AC 15 Nm/deg: λ_S = 0.400, λ_L = 0.025 /stride");
  EXPECT_NE(ml->commands.find("dt 2"), std::string::npos);
  EXPECT_NE(ml->commands.find("dt 3"), std::string::npos);
  EXPECT_NE(ml->commands.find("filledcurves"), std::string::npos);
  // VT: only the TC trial has a curve; the AC file's gap is a note.
  const json v = json::parse(vt->data.at(vt->name + ".plot.json"));
  int vt_curves = 0;
  for (const json& s : v["panels"][0]["series"]) vt_curves += s["style"] == "line" && !s.value("reference", false);
  EXPECT_EQ(vt_curves, 1);
  bool noted = false;
  for (const auto& n : c.notes) noted |= n.find("Divergence curve VT (ac_15)") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(DivergenceFigure, NoFieldAnywhereIsANoteAndNoFigure) {
  const ReportContent c = BuildReport({DetectResults(WriteAnalysis("none", "tibia", 5.0, 1.0, {}))});
  EXPECT_EQ(Find(c, "divergence"), nullptr);
  int notes = 0;
  for (const auto& n : c.notes) notes += n.find("Divergence curve") != std::string::npos;
  EXPECT_EQ(notes, 3);
}

TEST(DivergenceFigure, BrokenFitIsLeftOutNotDrawn) {
  const fs::path d = WriteAnalysis("badfit", "tibia", 5.0, 1.0, {"ml"});
  json a = json::parse(datasets::ReadFile(d / "analysis.json"));
  a["lyapunov"]["ml"]["divergence"]["long_fit"]["slope"] = nullptr;      // not a number
  a["lyapunov"]["ml"]["divergence"]["short_fit"]["to_strides"] = -1.0;  // empty range
  a["lyapunov"]["ap"]["divergence"] = a["lyapunov"]["ml"]["divergence"];
  a["lyapunov"]["ap"]["divergence"]["short_fit"] = {{"from_strides", 0.0}, {"to_strides", 0.5}, {"slope", -1e-4}, {"intercept", 0.0}};
  datasets::WriteFileAtomic(d / "analysis.json", a.dump());
  const ReportContent c = BuildReport({DetectResults(d)});
  const Figure* ml = Find(c, "divergence_ml");
  ASSERT_NE(ml, nullptr);
  for (const json& x : json::parse(ml->data.at(ml->name + ".plot.json"))["panels"][0]["series"])
    EXPECT_FALSE(x.value("reference", false)) << "a broken fit was drawn";
  EXPECT_EQ(ml->commands.find("λ_S ="), std::string::npos);
  // A slope that rounds to zero prints without a minus sign.
  const Figure* ap = Find(c, "divergence_ap");
  ASSERT_NE(ap, nullptr);
  EXPECT_NE(ap->commands.find("λ_S = 0.000 /stride"), std::string::npos) << ap->commands;
}

bool HaveGnuplot() { return std::system("gnuplot -V > /dev/null 2>&1") == 0; }

TEST(DivergenceFigure, GnuplotDrawsIt) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed (scripts/setup installs gnuplot-nox)";
  const fs::path out = Root() / "out";
  WriteReport({DetectResults(WriteAnalysis("tc2", "tibia", 5.0, 1.0, {"ml", "ap", "vt"}))}, out);
  int drawn = 0;
  for (const auto& e : fs::directory_iterator(out / "figures")) {
    const std::string n = e.path().filename().string();
    if (n.find("divergence") == std::string::npos || e.path().extension() != ".svg") continue;
    const std::string svg = datasets::ReadFile(e.path());
    EXPECT_TRUE(std::regex_search(svg, std::regex("<path[^>]*d=['\"]M[^'\"]*L"))) << n;
    ++drawn;
  }
  EXPECT_EQ(drawn, 3);
  const std::string html = datasets::ReadFile(out / "report.html");
  EXPECT_EQ(html.find("not drawn"), std::string::npos);
}

}  // namespace
}  // namespace ankletune::reports
