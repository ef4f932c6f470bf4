// The report of a two-terrain, two-subject study and of a two-terrain tuning
// job, checked the way a reader looks at it: headless Chromium renders and
// screenshots report.html, and every figure's manifest (<name>.plot.json,
// reports/plot.h: what the figure plots) is checked against readability
// rules a figure can fail:
//   - category labels unique within a panel, panel titles unique within a
//     figure, legend entries distinct within a figure;
//   - every plotted value (with its error bar) inside its panel's axis
//     range, and a series whose values vary by more than their error bars
//     spread over at least kMinVisibleFraction of its axis (a series
//     squashed flat — MOS_ML on MOS_AP's axis, costs 2.7-3.2 on a log axis
//     from 1 to 10 — fails);
//   - each tick label and legend entry is text in the drawn SVG;
//   - no plotted point under a key drawn inside the axes;
// and the paper's layout: Δλ one panel per terrain, MOS one panel per
// direction and side, moment-angle overlays per terrain with three
// marker symbols, divergence one panel per terrain with one colour per
// controller across figures, a linear tuning-history axis, K_d on the
// landscape's x axis with a colour bar, tables titled by terrain; the colour
// bar's numbers read from the SVG (present, increasing, on one scale that
// spans the costs it colours).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <algorithm>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "datasets/atomic_file.h"
#include "reports/report.h"
#include "reports/result_set.h"
#include "tests/reports/report_fixture.h"

namespace ankletune::reports {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// A series whose values differ by more than twice their error bars spreads
// over at least this fraction of its axis (≈ 12 px of a 400 px panel), and
// the panel's values together over at least kMinPanelFraction: the axis is
// fitted to what it shows, not to another quantity or a zero far away.
constexpr double kMinVisibleFraction = 0.03;
constexpr double kMinPanelFraction = 0.5;

fs::path Root() {
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path() / ("ankletune_reports_legibility_" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    return r;
  }();
  return root;
}

// The tuning fixture's evaluations (K_d, K, B_d, cost): costs between 2.7
// and 3.2 as the simulated demo's.
struct Evaluation {
  double kd, k, b, cost;
};
std::vector<Evaluation> TuningEvaluations() {
  std::vector<Evaluation> v;
  for (double kd : {10.0, 14.0, 18.0, 22.0})
    for (double k : {0.3, 0.6})
      for (double b : {0.0, 0.05})
        v.push_back({kd, k, b, 2.7 + 0.5 * ((kd - 16) * (kd - 16) / 36.0 + (k - 0.45) * (k - 0.45) * 4 + b) / 1.6});
  return v;
}

// result.json of a job with one run per terrain over K_d, K and B_d.
fs::path WriteTwoTerrainTuning() {
  const fs::path d = Root() / "tune";
  fs::create_directories(d);
  json runs = json::array();
  for (const char* terrain : {"63", "25"}) {
    json run;
    run["terrains"] = {terrain};
    int i = 0;
    for (const Evaluation& e : TuningEvaluations())
      run["history"].push_back({{"index", i++}, {"K_d_nm_per_deg", e.kd}, {"K", e.k}, {"B_d_nms_per_deg", e.b}, {"cost", e.cost}, {"ok", true}});
    run["optimum"] = {{"K_d_nm_per_deg", 16.0}, {"K", 0.45}, {"B_d_nms_per_deg", 0.0}};
    run["cost"] = {{"tuned", 2.71}, {"tc", 3.05}, {"ac10", 2.93}};
    runs.push_back(run);
  }
  json r;
  r["runs"] = runs;
  r["stride_rule"] = {{"text", "first min(25, n - 175) of n detected strides dropped as transients (none when n <= 175), "
                               "next 175 usable strides kept"}};
  datasets::WriteFileAtomic(d / "result.json", r.dump());
  return d;
}

std::string XmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else o += c;
  }
  return o;
}

struct Report {
  fs::path out;
  std::map<std::string, json> manifests;  // figure name -> manifest
  std::string md;
};

const Report& TheReport() {
  static const Report r = [] {
    Report x;
    std::vector<ResultDir> in;
    for (const fs::path& d : testing::WriteStudy(Root())) in.push_back(DetectResults(d));
    in.push_back(DetectResults(WriteTwoTerrainTuning()));
    x.out = Root() / "report";
    WriteReport(in, x.out);
    for (const auto& e : fs::directory_iterator(x.out / "figures")) {
      const std::string n = e.path().filename().string();
      const std::string suffix = ".plot.json";
      if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
        x.manifests[n.substr(0, n.size() - suffix.size())] = json::parse(datasets::ReadFile(e.path()));
    }
    x.md = datasets::ReadFile(x.out / "report.md");
    return x;
  }();
  return r;
}

std::vector<const json*> Figures(const std::string& stem) {
  std::vector<const json*> v;
  for (const auto& [name, m] : TheReport().manifests)
    if (name.find(stem) != std::string::npos) v.push_back(&m);
  return v;
}

double Scale(double v, bool log) { return log ? std::log10(v) : v; }

TEST(FigureLegibility, ChromiumRendersEveryFigureAndTakesAScreenshot) {
  const Report& r = TheReport();
  const char* chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << "no /usr/bin/chromium: add `chromium` via scripts/setup to run this test";
  const fs::path profile = Root() / "chromium_profile";
  fs::remove_all(profile);
  fs::create_directories(profile);
  const fs::path png = Root() / "screenshot.png";
  const std::string cmd = std::string(chromium) +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
      " --disable-component-update --disable-sync --user-data-dir=" + profile.string() +
      " --virtual-time-budget=5000 --window-size=1200,6000 --screenshot=" + png.string() + " file://" +
      (r.out / "report.html").string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string shot = datasets::ReadFile(png);
  ASSERT_GT(shot.size(), 10000u);
  EXPECT_EQ(shot.substr(1, 3), "PNG");
  // Every Plot figure of the page left its manifest; every figure is in the HTML.
  const std::string html = datasets::ReadFile(r.out / "report.html");
  for (const auto& [name, m] : r.manifests) EXPECT_NE(html.find("<figure id=\"" + name + "\""), std::string::npos) << name;
  EXPECT_GE(r.manifests.size(), 12u);
}

TEST(FigureLegibility, LabelsUniqueLegendDistinctValuesInsideVisibleAxes) {
  const Report& r = TheReport();
  ASSERT_FALSE(r.manifests.empty());
  for (const auto& [name, m] : r.manifests) {
    const std::string svg = datasets::ReadFile(r.out / "figures" / (name + ".svg"));
    std::set<std::string> titles, legend;
    for (const json& p : m["panels"]) {
      const std::string where = name + " / " + p["title"].get<std::string>();
      if (m["panels"].size() > 1) {
        EXPECT_TRUE(titles.insert(p["title"].get<std::string>()).second) << where;
      }
      std::set<std::string> tics;
      for (const json& t : p["xtic_labels"]) {
        EXPECT_TRUE(tics.insert(t.get<std::string>()).second) << where << ": tick label repeats: " << t;
        EXPECT_NE(svg.find(">" + XmlEscape(t.get<std::string>()) + "<"), std::string::npos) << where << ": " << t;
      }
      for (const json& l : p["legend"]) {
        EXPECT_TRUE(legend.insert(l.get<std::string>()).second) << name << ": legend entry repeats: " << l;
        EXPECT_NE(svg.find(XmlEscape(l.get<std::string>())), std::string::npos) << where << ": legend " << l;
      }
      const bool log = p["log_y"].get<bool>();
      const double y0 = p["y_range"][0], y1 = p["y_range"][1], x0 = p["x_range"][0], x1 = p["x_range"][1];
      ASSERT_LT(y0, y1) << where;
      ASSERT_LT(x0, x1) << where;
      const double axis = Scale(y1, log) - Scale(y0, log);
      double panel_lo = 1e300, panel_hi = -1e300;
      for (const json& s : p["series"]) {
        double lo = 1e300, hi = -1e300, max_err = 0.0;
        for (size_t i = 0; i < s["y"].size(); ++i) {
          if (s["y"][i].is_null() || s["x"][i].is_null()) continue;
          const double x = s["x"][i], y = s["y"][i];
          const double e = s.contains("err") && s["err"][i].is_number() ? s["err"][i].get<double>() : 0.0;
          EXPECT_GE(x, x0) << where << " " << s["label"];
          EXPECT_LE(x, x1) << where << " " << s["label"];
          EXPECT_GE(y - e, y0 - 1e-9 * std::fabs(y0)) << where << " " << s["label"];
          EXPECT_LE(y + e, y1 + 1e-9 * std::fabs(y1)) << where << " " << s["label"];
          lo = std::min(lo, y);
          hi = std::max(hi, y);
          max_err = std::max(max_err, e);
          panel_lo = std::min(panel_lo, y - e);
          panel_hi = std::max(panel_hi, y + e);
        }
        // A category panel's series runs across categories (a controller over
        // ML/AP/VT): only the panel's values together must fill the axis.
        if (!p["xtic_labels"].empty() || s.value("reference", false)) continue;
        if (!(hi > lo) || hi - lo <= 2.0 * max_err) continue;  // flat, or variation within its error bars
        const double visible = (Scale(hi, log) - Scale(lo, log)) / axis;
        EXPECT_GE(visible, kMinVisibleFraction) << where << ": series '" << s["label"].get<std::string>() << "' spans "
                                                << lo << "-" << hi << " on an axis " << y0 << "-" << y1;
      }
      // A key drawn inside the axes ("top right", …) sits in that corner: no
      // plotted point may lie in the corner's 30 % × 30 % of the axes, where
      // the key's sample symbols would be read as data.
      const std::string key = p.value("key", "");
      const bool inside = !key.empty() && key.find("below") == std::string::npos &&
                          key.find("above") == std::string::npos && key.find("outside") == std::string::npos;
      if (inside) {
        const bool right = key.find("right") != std::string::npos, top = key.find("top") != std::string::npos;
        for (const json& s : p["series"]) {
          if (s["style"] != "points" && s["style"] != "palette_points" && s["style"] != "error_points") continue;
          for (size_t i = 0; i < s["y"].size(); ++i) {
            if (s["y"][i].is_null() || s["x"][i].is_null()) continue;
            const double fx = (s["x"][i].get<double>() - x0) / (x1 - x0);
            const double fy = (Scale(s["y"][i].get<double>(), log) - Scale(y0, log)) / axis;
            const bool in_x = right ? fx > 0.7 : fx < 0.3, in_y = top ? fy > 0.7 : fy < 0.3;
            EXPECT_FALSE(in_x && in_y) << where << ": point (" << s["x"][i] << ", " << s["y"][i] << ") of '"
                                       << s["label"].get<std::string>() << "' under the key (" << key << ")";
          }
        }
      }
      if (panel_hi > panel_lo) {
        EXPECT_GE((Scale(panel_hi, log) - Scale(panel_lo, log)) / axis, kMinPanelFraction)
            << where << ": values " << panel_lo << "-" << panel_hi << " on an axis " << y0 << "-" << y1;
      }
    }
  }
}

TEST(FigureLegibility, PaperLayout) {
  const Report& r = TheReport();
  // Δλ: rows λ_S, λ_L; one panel per compliant terrain; ML/AP/VT categories.
  const auto dl = Figures("delta_lambda");
  ASSERT_EQ(dl.size(), 1u);
  const json& d = *dl[0];
  ASSERT_EQ(d["panels"].size(), 4u);
  EXPECT_EQ(d["panels"][0]["title"], "Δλ_S, 63 kN/m");
  EXPECT_EQ(d["panels"][1]["title"], "Δλ_S, 25 kN/m");
  EXPECT_EQ(d["panels"][0]["xtic_labels"], json({"ML", "AP", "VT"}));
  // Legend: the controllers in the paper's colours, then the subjects.
  std::map<std::string, std::string> colour;
  for (const json& s : d["panels"][0]["series"])
    if (s["style"] == "bars" && !s["label"].get<std::string>().empty()) colour[s["label"]] = s["colour"];
  EXPECT_EQ(colour["TC rigid"], "#0072bd");
  EXPECT_EQ(colour["TC compliant"], "#d95319");
  EXPECT_EQ(colour["AC 10 Nm/deg"], "#edb120");
  EXPECT_EQ(colour["AC 15 Nm/deg"], "#7e2f8e");
  EXPECT_EQ(colour["AC 20 Nm/deg"], "#77ac30");
  std::set<int> subject_markers;
  for (const json& s : d["panels"][0]["series"])
    if (s["label"] == "S1" || s["label"] == "S2") subject_markers.insert(s["point_type"].get<int>());
  EXPECT_EQ(subject_markers.size(), 2u);
  // Subject markers carry the within-trial SD as error bars.
  bool error_bars = false;
  for (const json& s : d["panels"][2]["series"])
    if (s["style"] == "error_points") error_bars |= s["err"][0].get<double>() > 0.0;
  EXPECT_TRUE(error_bars);

  // MOS: ML and AP on their own axes, per side.
  const auto mos = Figures("mos_bars");
  ASSERT_EQ(mos.size(), 1u);
  const json& m = *mos[0];
  ASSERT_EQ(m["panels"].size(), 4u);
  EXPECT_EQ(m["panels"][0]["title"], "MOS_ML, left");
  EXPECT_EQ(m["panels"][3]["title"], "MOS_AP, right");
  EXPECT_LT(m["panels"][0]["y_range"][1].get<double>(), m["panels"][2]["y_range"][0].get<double>())
      << "MOS_ML's axis reaches into MOS_AP's values";
  EXPECT_EQ(m["panels"][0]["xtic_labels"], json({"rigid", "63 kN/m", "25 kN/m"}));

  // Moment-angle: one overlay per terrain, four controllers, three symbols.
  const auto ma = Figures("moment_angle");
  ASSERT_EQ(ma.size(), 2u);
  for (const json* f : ma) {
    std::set<std::string> colours, labels;
    std::set<int> symbols;
    for (const json& s : (*f)["panels"][0]["series"]) {
      if (s["style"] == "line") colours.insert(s["colour"].get<std::string>());
      if (s["style"] == "points" && s["x"].size() == 1) symbols.insert(s["point_type"].get<int>());
    }
    EXPECT_EQ(colours.size(), 4u) << f->dump().substr(0, 300);
    EXPECT_EQ(symbols.size(), 3u);
  }

  // Divergence: per direction, one panel per terrain; AC 20 in one colour everywhere.
  const auto dv = Figures("divergence_");
  ASSERT_EQ(dv.size(), 3u);
  std::set<std::string> ac20;
  for (const json* f : dv) {
    ASSERT_EQ((*f)["panels"].size(), 2u);
    for (const json& p : (*f)["panels"])
      for (const json& s : p["series"])
        if (s["label"].get<std::string>().rfind("AC 20 Nm/deg", 0) == 0) ac20.insert(s["colour"].get<std::string>());
  }
  EXPECT_EQ(ac20, std::set<std::string>({"#77ac30"}));

  // Tuning: linear history axis over 2.7-3.2; K_d on the landscape's x axis with a numbered colour bar.
  const auto th = Figures("tuning_history");
  ASSERT_EQ(th.size(), 2u);
  for (const json* f : th) EXPECT_FALSE((*f)["panels"][0]["log_y"].get<bool>());
  const auto cl = Figures("cost_landscape");
  ASSERT_EQ(cl.size(), 2u);
  for (const json* f : cl) {
    for (const json& p : (*f)["panels"]) {
      EXPECT_EQ(p["xlabel"], "K_d_nm_per_deg");
      ASSERT_TRUE(p.contains("colour_bar"));
      EXPECT_LT(p["colour_bar"]["range"][0].get<double>(), p["colour_bar"]["range"][1].get<double>());
    }
  }
  // Tables titled by terrain, and the stride rule stated.
  EXPECT_NE(r.md.find("Tuned optimum, 63 kN/m"), std::string::npos);
  EXPECT_NE(r.md.find("Tuned optimum, 25 kN/m"), std::string::npos);
  EXPECT_EQ(r.md.find("run 1"), std::string::npos);
  EXPECT_NE(r.md.find("first min(25, n - 175)"), std::string::npos);
}

// The colour bar as drawn: gnuplot's SVG paints the bar as horizontal strips
// (polygons sharing one x extent) and writes each number left-aligned right
// of the bar, after the path of its tick mark. The numbers must be there
// (at least three), increase up the bar, sit evenly (one linear scale), and
// the scale they define must run over the whole range of the costs the
// fixture wrote (TuningEvaluations, not the manifest) and not much beyond,
// so the colours of the evaluated points differ.
struct ColourBarTick {
  double y_px, value;
};

TEST(FigureLegibility, CostLandscapeColourBarIsNumberedOverTheCostsItColours) {
  const Report& r = TheReport();
  double cost_lo = 1e300, cost_hi = -1e300;
  for (const Evaluation& e : TuningEvaluations()) {
    cost_lo = std::min(cost_lo, e.cost);
    cost_hi = std::max(cost_hi, e.cost);
  }
  int figures = 0;
  for (const auto& [name, m] : r.manifests) {
    if (name.find("cost_landscape") == std::string::npos) continue;
    ++figures;
    SCOPED_TRACE(name);
    const std::string svg = datasets::ReadFile(r.out / "figures" / (name + ".svg"));
    // The bar: strips x0,y0 x1,y0 x1,y1 x0,y1.
    static const std::regex strip(R"re(<polygon fill = 'rgb\([^']*\)'[^>]*points = '([\d.]+),([\d.]+) ([\d.]+),([\d.]+) ([\d.]+),([\d.]+) ([\d.]+),([\d.]+) '/>)re");
    double bar_x0 = 0, bar_x1 = 0, bar_top = 1e300, bar_bottom = -1e300;
    int strips = 0;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), strip); it != std::sregex_iterator(); ++it) {
      const double x0 = std::stod((*it)[1]), x1 = std::stod((*it)[3]);
      if (strips == 0) {
        bar_x0 = x0;
        bar_x1 = x1;
      }
      if (std::fabs(x0 - bar_x0) > 0.01 || std::fabs(x1 - bar_x1) > 0.01) continue;
      ++strips;
      for (int k : {2, 6}) {
        bar_top = std::min(bar_top, std::stod((*it)[k]));
        bar_bottom = std::max(bar_bottom, std::stod((*it)[k]));
      }
    }
    ASSERT_GE(strips, 10) << "no colour gradient drawn";
    // Its numbers: tick mark (last segment of the path), then the label right of the bar.
    static const std::regex tick(
        R"re(M([\d.]+),([\d.]+) L[\d.]+,[\d.]+\s*'/>\s*<g transform="translate\(([\d.]+),([\d.]+)\)"[^>]*text-anchor="start">\s*<text>([^<]*)</text>)re");
    std::vector<ColourBarTick> ticks;
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), tick); it != std::sregex_iterator(); ++it) {
      const double label_x = std::stod((*it)[3]);
      if (label_x < bar_x1 || label_x > bar_x1 + 40.0) continue;
      const std::string text = (*it)[5];
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      ASSERT_TRUE(end != text.c_str() && *end == '\0') << "colour bar label is not a number: '" << text << "'";
      ticks.push_back({std::stod((*it)[2]), v});
    }
    ASSERT_GE(ticks.size(), 3u) << "the colour bar has fewer than three numbers";
    std::sort(ticks.begin(), ticks.end(), [](const ColourBarTick& a, const ColourBarTick& b) { return a.y_px > b.y_px; });
    for (size_t i = 1; i < ticks.size(); ++i)
      EXPECT_GT(ticks[i].value, ticks[i - 1].value) << "colour bar numbers do not increase up the bar";
    // One linear scale: value = a + b·y through the end ticks, the others on it.
    const ColourBarTick &t0 = ticks.front(), &t1 = ticks.back();
    const double per_px = (t1.value - t0.value) / (t1.y_px - t0.y_px);
    for (const ColourBarTick& t : ticks)
      EXPECT_NEAR(t.value, t0.value + per_px * (t.y_px - t0.y_px), 0.01 * (t1.value - t0.value)) << "uneven colour bar numbers";
    const double v_bottom = t0.value + per_px * (bar_bottom - t0.y_px);
    const double v_top = t0.value + per_px * (bar_top - t0.y_px);
    EXPECT_LE(v_bottom, cost_lo + 1e-3 * (cost_hi - cost_lo)) << "the bar starts above the lowest cost " << cost_lo;
    EXPECT_GE(v_top, cost_hi - 1e-3 * (cost_hi - cost_lo)) << "the bar ends below the highest cost " << cost_hi;
    EXPECT_GE((cost_hi - cost_lo) / (v_top - v_bottom), 0.5)
        << "costs " << cost_lo << "-" << cost_hi << " fill less than half of a bar " << v_bottom << "-" << v_top;
    // The numbers themselves reach over the costs to within one step.
    const double step = ticks[1].value - ticks[0].value;
    EXPECT_LE(ticks.front().value, cost_lo + step);
    EXPECT_GE(ticks.back().value, cost_hi - step);
  }
  EXPECT_EQ(figures, 2);
}

}  // namespace
}  // namespace ankletune::reports
