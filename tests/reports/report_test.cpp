#include "reports/report.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "tests/reports/report_fixture.h"

namespace ankletune::reports {
namespace {

namespace fs = std::filesystem;

fs::path Root() {
  static const fs::path root = [] {
    // One directory per process: ctest -j runs the TESTs of this file in parallel.
    const fs::path r = fs::temp_directory_path() / ("ankletune_reports_report_" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    return r;
  }();
  return root;
}

// lut.json + fit_report.json with a plane M = 2 x + 0.5 y on a 4 x 3 grid.
fs::path WriteLutDir() {
  const fs::path d = Root() / "lut";
  fs::create_directories(d);
  nlohmann::json lut;
  lut["lut1"]["x"] = {{"min", 0.0}, {"step", 1.0}, {"count", 4}};
  lut["lut1"]["y"] = {-10.0, 0.0, 10.0};
  for (double x : {0.0, 1.0, 2.0, 3.0})
    for (double y : {-10.0, 0.0, 10.0}) {
      lut["lut1"]["moment_nm"].push_back(2.0 * x + 0.5 * y);
      lut["lut1"]["std_err_nm"].push_back(0.1 + 0.01 * x);
      lut["lut1"]["covered"].push_back(x < 3.0);
    }
  datasets::WriteFileAtomic(d / "lut.json", lut.dump());
  nlohmann::json fit;
  fit["cv_curve"] = nlohmann::json::parse(R"([{"smoothness_weight": 1, "cv_rms_nm": 0.6}, {"smoothness_weight": 10, "cv_rms_nm": 0.5}, {"smoothness_weight": 100, "cv_rms_nm": 0.55}])");
  fit["inversion_max_err_nm"] = 0.006;
  // ident/fit_report_inversion.h layout: values[i_angle * moment.count + i_moment].
  fit["inversion_error"] = nlohmann::json::parse(R"({
    "ankle_angle_deg": {"quantity": "ankle_angle_deg", "min": -10, "step": 10, "count": 3},
    "moment_nm": {"quantity": "moment_nm", "min": 0, "step": 5, "count": 2},
    "position_err_mm": [0.01, -0.02, null, 0.03, 0.0, -0.005],
    "moment_err_nm": [0.002, -0.004, null, 0.006, 0.0, -0.001]})");
  datasets::WriteFileAtomic(d / "fit_report.json", fit.dump());
  return d;
}

// A result.json: a search over a bowl J = (K_d - 15)^2 / 100 + (K - 1.5)^2.
fs::path WriteTuningDir() {
  const fs::path d = Root() / "tune";
  fs::create_directories(d);
  nlohmann::json run;
  int i = 0;
  for (double kd : {10.0, 15.0, 20.0})
    for (double k : {1.0, 1.5, 2.0}) {
      const double j = (kd - 15) * (kd - 15) / 100 + (k - 1.5) * (k - 1.5) + 1e-3;
      run["history"].push_back({{"index", i++}, {"K_d_nm_per_deg", kd}, {"K", k}, {"cost", j}, {"ok", true}});
    }
  run["optimum"] = {{"K_d_nm_per_deg", 15.0}, {"K", 1.5}};
  run["cost"] = {{"start", 0.5}, {"tuned", 0.001}};
  run["fresh_seed_statistics"]["63"]["summary"] = {"beats AC20 by 0.050 ± 0.025 (p = 0.10, 6 seeds)"};
  nlohmann::json r;
  r["runs"] = nlohmann::json::array({run});
  datasets::WriteFileAtomic(d / "result.json", r.dump());
  return d;
}

struct Reports : ::testing::Test {
  static void SetUpTestSuite() {
    analysis_ = new fs::path(testing::WriteAnalysisDir(Root()));
    comparison_ = new fs::path(testing::WriteComparisonDir(Root()));
    lut_ = new fs::path(WriteLutDir());
    tune_ = new fs::path(WriteTuningDir());
  }
  static std::vector<ResultDir> All() {
    return {DetectResults(*analysis_), DetectResults(*comparison_), DetectResults(*lut_), DetectResults(*tune_)};
  }
  static fs::path* analysis_;
  static fs::path* comparison_;
  static fs::path* lut_;
  static fs::path* tune_;
};
fs::path* Reports::analysis_ = nullptr;
fs::path* Reports::comparison_ = nullptr;
fs::path* Reports::lut_ = nullptr;
fs::path* Reports::tune_ = nullptr;

TEST_F(Reports, StanceSwingSplitAndControllerColourKept) {
  const ReportContent c = BuildReport({DetectResults(*analysis_)});
  const Figure* ma = nullptr;
  const Figure* qs = nullptr;
  for (const auto& f : c.figures) {
    if (f.name.find("moment_angle") != std::string::npos) ma = &f;
    if (f.name.find("quasi_stiffness") != std::string::npos) qs = &f;
  }
  ASSERT_NE(ma, nullptr);
  ASSERT_NE(qs, nullptr);
  // 101 cycle points, stance ends at 60 %: points 0..60 stance, 60..100
  // swing (dashed); three markers, each its own symbol.
  const nlohmann::json m = nlohmann::json::parse(ma->data.at(ma->name + ".plot.json"));
  const nlohmann::json& series = m["panels"][0]["series"];
  ASSERT_GE(series.size(), 5u);
  EXPECT_EQ(series[0]["x"].size(), 61u);
  EXPECT_EQ(series[1]["x"].size(), 41u);
  EXPECT_NE(ma->commands.find("dt 2"), std::string::npos);  // swing dashed
  std::set<int> symbols;
  for (size_t i = 2; i < 5; ++i) {
    EXPECT_EQ(series[i]["x"].size(), 1u);
    symbols.insert(series[i]["point_type"].get<int>());
  }
  EXPECT_EQ(symbols.size(), 3u);
  // AC 15 Nm/deg in the paper's purple in both figures; K_d = 15 drawn dashed at 15.
  const std::string colour = "#7e2f8e";
  EXPECT_EQ(series[0]["colour"], colour);
  EXPECT_NE(ma->commands.find(colour), std::string::npos);
  EXPECT_NE(qs->commands.find(colour), std::string::npos);
  const nlohmann::json q = nlohmann::json::parse(qs->data.at(qs->name + ".plot.json"));
  bool kd = false;
  for (const auto& x : q["panels"][0]["series"])
    kd |= x["label"] == "K_d" && x["y"][0].get<double>() == 15.0 && x["y"][1].get<double>() == 15.0;
  EXPECT_TRUE(kd) << q.dump();
  // Per direction: a divergence figure when gait/ wrote the curve, else a
  // note (never an empty frame).
  const nlohmann::json a = DetectResults(*analysis_).analysis;
  for (const char* d : {"ml", "ap", "vt"}) {
    const bool has = a["lyapunov"].contains(d) && a["lyapunov"][d].contains("divergence");
    bool figure = false, noted = false;
    for (const auto& f : c.figures) figure |= f.name.find(std::string("divergence_") + d) != std::string::npos;
    for (const auto& n : c.notes) noted |= n.find(std::string("lyapunov.") + d + ".divergence") != std::string::npos;
    EXPECT_EQ(figure, has) << d;
    EXPECT_EQ(noted, !has) << d;
  }
}

TEST(ControllerColour, StableAcrossCallsAndDistinct) {
  const std::vector<std::string> all{"TC", "AC 10", "AC 15"};
  EXPECT_EQ(ControllerColour("TC", all), ControllerColour("TC", {"AC 15", "TC", "AC 10"}));
  EXPECT_NE(ControllerColour("TC", all), ControllerColour("AC 10", all));
  EXPECT_NE(ControllerColour("AC 15", all), ControllerColour("AC 10", all));
}

TEST_F(Reports, WritesHtmlMarkdownAndFigures) {
  const fs::path out = Root() / "out";
  WriteReport(All(), out);
  const std::string html = datasets::ReadFile(out / "report.html");
  const std::string md = datasets::ReadFile(out / "report.md");
  EXPECT_NE(html.find("<table class=\"paper\">"), std::string::npos);
  EXPECT_NE(md.find("| Subject"), std::string::npos);
  EXPECT_NE(md.find("Average"), std::string::npos);
  EXPECT_EQ(html.find("http://www.w3.org/Graphics"), std::string::npos);  // no DOCTYPE inside HTML
  EXPECT_EQ(html.find("<link"), std::string::npos);                      // nothing fetched
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  size_t figures = 0;
  for (size_t p = html.find("<figure "); p != std::string::npos; p = html.find("<figure ", p + 1)) ++figures;
  EXPECT_GE(figures, 10u);
  for (const auto& e : fs::directory_iterator(out / "figures")) {
    if (e.path().extension() == ".svg") {
      EXPECT_TRUE(fs::exists(fs::path(e.path()).replace_extension(".png")));
    }
  }
  EXPECT_THROW(WriteReport(All(), Root() / "bad", ReportOptions{2.0}), datasets::InputError);
  EXPECT_FALSE(fs::exists(Root() / "bad"));
}

TEST_F(Reports, TuningSaysByHowMuchTheTunedSetBeatsEachReference) {
  const ReportContent c = BuildReport({DetectResults(*tune_)});
  // One row of the table (its columns padded to align): the terrain, then
  // the sentence.
  const std::string sentence = "| beats AC20 by 0.050 ± 0.025 (p = 0.10, 6 seeds) |";
  const size_t at = c.markdown.find(sentence);
  ASSERT_NE(at, std::string::npos) << c.markdown;
  const size_t line = c.markdown.rfind('\n', at) + 1;
  EXPECT_EQ(c.markdown.substr(line, 5), "| 63 ") << c.markdown.substr(line, at - line);
  EXPECT_NE(c.tables_html.find("beats AC20 by 0.050 ± 0.025 (p = 0.10, 6 seeds)"), std::string::npos);
}

TEST_F(Reports, LutInversionErrorMapFromTheGrid) {
  const ReportContent c = BuildReport({DetectResults(*lut_)});
  const Figure* inv = nullptr;
  for (const auto& f : c.figures)
    if (f.name.find("lut_inversion_error") != std::string::npos) inv = &f;
  ASSERT_NE(inv, nullptr);
  // Angle-major blocks (one gnuplot scan line per angle), NaN for null.
  EXPECT_EQ(inv->data.at(inv->name + ".dat"),
            "-10 0 0.01\n-10 5 -0.02\n\n0 0 NaN\n0 5 0.03\n\n10 0 0\n10 5 -0.005\n\n");
  // Symmetric colour range from the largest |error|, 0.03 mm.
  EXPECT_NE(inv->commands.find("set cbrange [-0.03:0.03]"), std::string::npos) << inv->commands;
  EXPECT_NE(inv->caption.find("0.006 N·m"), std::string::npos);
  for (const auto& n : c.notes) EXPECT_EQ(n.find("LUT inversion error"), std::string::npos) << n;
}

// The λ table's asterisks from the comparison gait/ wrote: a cell carries *
// exactly when that trial's rank-sum p_s / p_l is below alpha.
TEST_F(Reports, LambdaAsterisksFollowTheComparisonPValues) {
  constexpr double kAlpha = 0.01;
  const ResultDir r = DetectResults(*comparison_);
  const ReportContent c = BuildReport({r});
  std::string table;
  size_t checked = 0;
  for (const auto& t : r.comparison["trials"]) {
    if (t.value("is_baseline", false)) continue;
    for (const char* d : {"ml", "ap", "vt"}) {
      const auto& l = t["lyapunov"][d];
      for (const char* w : {"s", "l"}) {
        const std::string key = std::string("p_") + w;
        if (!l.contains(key) || !l[key].is_number()) continue;
        const double mean = l[std::string("lambda_") + w]["mean"].get<double>();
        char cell[32];
        std::snprintf(cell, sizeof(cell), "%.3f", std::fabs(mean) < 5e-4 ? 0.0 : mean);  // no "-0.000"
        const bool star = l[key].get<double>() < kAlpha;
        // The cell as the table writes it: optional bold, then * or not.
        const std::string bold = l.value(std::string("improved_") + w, false) ? "**" : "";
        const std::string expected = bold + cell + bold + (star ? "*" : "");
        EXPECT_NE(c.markdown.find("| " + expected + " "), std::string::npos)
            << t["subject"] << " " << t["controller"] << " " << d << " " << expected;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 0u);
}

// Headless Debian chromium opens the report: every inline SVG has plotted
// paths, every <img> decoded (naturalWidth > 0, recorded by the report's
// own script into data attributes), the tables are in the DOM, and a
// screenshot is written.
TEST_F(Reports, RendersInHeadlessChromium) {
  const char* chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << "no /usr/bin/chromium: add `chromium` via scripts/setup to run this test";
  const fs::path out = Root() / "browser";
  WriteReport(All(), out);
  const fs::path profile = Root() / "chromium_profile";
  fs::remove_all(profile);
  const std::string flags = std::string(chromium) +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
      " --disable-component-update --disable-sync --virtual-time-budget=5000 --user-data-dir=" + profile.string();
  const fs::path dom = Root() / "dom.html";
  const fs::path png = Root() / "screenshot.png";
  ASSERT_EQ(std::system((flags + " --dump-dom file://" + (out / "report.html").string() + " > " + dom.string() + " 2>/dev/null").c_str()), 0);
  ASSERT_EQ(std::system((flags + " --window-size=1100,2000 --screenshot=" + png.string() + " file://" + (out / "report.html").string() + " > /dev/null 2>&1").c_str()), 0);
  const std::string d = datasets::ReadFile(dom);
  std::smatch m;
  // Each figure is inline once, as an SVG (with plotted paths) or, when
  // dense, as a PNG (decoded): together they are every figure.
  ASSERT_TRUE(std::regex_search(d, m, std::regex("data-images-ok=\"(\\d+)/(\\d+)\""))) << d.substr(0, 500);
  EXPECT_EQ(m[1], m[2]);
  const int images = std::stoi(m[2]);
  ASSERT_TRUE(std::regex_search(d, m, std::regex("data-svgs-with-paths=\"(\\d+)/(\\d+)\"")));
  EXPECT_EQ(m[1], m[2]);
  const int svgs = std::stoi(m[2]);
  ASSERT_TRUE(std::regex_search(d, m, std::regex("data-figures=\"(\\d+)\"")));
  EXPECT_EQ(images + svgs, std::stoi(m[1]));
  EXPECT_GE(std::stoi(m[1]), 10);
  EXPECT_GE(svgs, 8);
  EXPECT_NE(d.find("<table class=\"paper\">"), std::string::npos);
  EXPECT_NE(d.find("Margin of stability"), std::string::npos);
  const std::string shot = datasets::ReadFile(png);
  ASSERT_GT(shot.size(), 1000u);
  EXPECT_EQ(shot.substr(1, 3), "PNG");
}

}  // namespace
}  // namespace ankletune::reports
