// Inputs gnuplot cannot take as they come, drawn through the real gnuplot:
// the comparison of a reduced one-terrain job (one subject, TC + two AC, no
// significant MOS difference: its asterisk file used to hold only NaN and
// gnuplot 5.4 crashed, exit 139, on the `with labels` element), a direction
// whose λ failed in every trial (an all-NaN histogram column is a gnuplot
// error), a one-variable tuning run with a zero cost (no log axis on zero),
// a single evaluation, a constant LUT with no inversion grid. Every figure
// must be drawn in the one batch (no "not drawn" note), and a figure
// gnuplot does fail on costs only that figure.
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/stat.h>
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

fs::path Root() {
  static const fs::path root = [] {
    const fs::path r = fs::temp_directory_path() / ("ankletune_reports_degenerate_" + std::to_string(::getpid()));
    fs::remove_all(r);
    fs::create_directories(r);
    return r;
  }();
  return root;
}

json Lyapunov(double ls, double ll, bool baseline) {
  json j;
  for (const char* d : {"ml", "ap"}) {
    j[d] = {{"lambda_s", {{"mean", ls}, {"sd", 0.002}, {"n", 25}}},
            {"lambda_l", {{"mean", ll}, {"sd", 0.001}, {"n", 25}}},
            {"delta_lambda_s", baseline ? 0.0 : ls - 0.24},
            {"delta_lambda_l", baseline ? 0.0 : ll - 0.0002},
            {"improved_s", !baseline && ls < 0.24},
            {"improved_l", false}};
  }
  j["vt"] = {{"error", "no windows"}};  // λ failed in this direction everywhere
  return j;
}

json Mos(bool baseline, double p) {
  json m;
  for (const char* side : {"left", "right"})
    for (const char* k : {"ml_mm", "ap_mm"})
      m[side][k] = {{"mean", std::string(k) == "ml_mm" ? 50.5 : 267.0}, {"sd", 1.0}, {"n", 175},
                    {"p", baseline ? json(nullptr) : json(p)}, {"significant", false}, {"improved", !baseline}};
  return m;
}

// comparison.json of the reduced e2e job: one subject, one terrain.
fs::path WriteReducedComparison() {
  const fs::path d = Root() / "compare";
  fs::create_directories(d);
  json c;
  c["alpha"] = 0.05;
  const std::vector<std::pair<std::string, double>> trials = {{"TC", 0.24}, {"AC 10 Nm/deg", 0.2175}, {"AC 20 Nm/deg", 0.2355}};
  for (const auto& [ctl, ls] : trials) {
    const bool base = ctl == "TC";
    json t = {{"subject", "S1"}, {"terrain", "63 kN/m"}, {"controller", ctl}, {"is_baseline", base}};
    t["lyapunov"] = Lyapunov(ls, 0.0002, base);
    t["mos"] = Mos(base, 0.59);
    c["trials"].push_back(t);
    json a = {{"terrain", "63 kN/m"}, {"controller", ctl}, {"is_baseline", base}, {"n_subjects", 1}};
    a["lyapunov"] = t["lyapunov"];
    a["mos"] = t["mos"];
    c["averages"].push_back(a);
  }
  datasets::WriteFileAtomic(d / "comparison.json", c.dump());
  return d;
}

// A one-variable tuning run: a failed evaluation (cost null), a zero cost.
fs::path WriteOneVariableTuning(int evaluations) {
  const fs::path d = Root() / ("tune" + std::to_string(evaluations));
  fs::create_directories(d);
  json run;
  for (int i = 0; i < evaluations; ++i)
    run["history"].push_back({{"index", i}, {"K_d_nm_per_deg", 10.0 + i}, {"cost", i == 1 ? json(nullptr) : json(i == 2 ? 0.0 : 1.0 / (1 + i))}, {"ok", i != 1}});
  run["optimum"] = {{"K_d_nm_per_deg", 12.0}};
  run["cost"] = {{"tuned", 0.0}, {"tc", 6.0}};
  json r;
  r["runs"] = json::array({run});
  datasets::WriteFileAtomic(d / "result.json", r.dump());
  return d;
}

// A constant 2 x 2 LUT, nothing covered, no inversion grid.
fs::path WriteConstantLut() {
  const fs::path d = Root() / "lut";
  fs::create_directories(d);
  json lut;
  lut["lut1"]["x"] = {{"min", 0.0}, {"step", 1.0}, {"count", 2}};
  lut["lut1"]["y"] = {{"min", -5.0}, {"step", 10.0}, {"count", 2}};
  lut["lut1"]["moment_nm"] = {3.0, 3.0, 3.0, 3.0};
  lut["lut1"]["std_err_nm"] = {0.0, 0.0, 0.0, 0.0};
  lut["lut1"]["covered"] = {false, false, false, false};
  datasets::WriteFileAtomic(d / "lut.json", lut.dump());
  json fit;
  fit["cv_curve"] = json::parse(R"([{"smoothness_weight": 0, "cv_rms_nm": 0.6}, {"smoothness_weight": 10, "cv_rms_nm": 0.5}])");
  fit["inversion_error"] = {{"ankle_angle_deg", {{"min", -5.0}, {"step", 5.0}, {"count", 3}}},
                            {"moment_nm", {{"min", 0.0}, {"step", 1.0}, {"count", 2}}},
                            {"position_err_mm", json::array({nullptr, nullptr, nullptr, nullptr, nullptr, nullptr})},
                            {"moment_err_nm", json::array({nullptr, nullptr, nullptr, nullptr, nullptr, nullptr})}};
  datasets::WriteFileAtomic(d / "fit_report.json", fit.dump());
  return d;
}

const Figure* Find(const ReportContent& c, const std::string& stem) {
  for (const auto& f : c.figures)
    if (f.name.find(stem) != std::string::npos) return &f;
  return nullptr;
}


json Manifest(const Figure& f) { return json::parse(f.data.at(f.name + ".plot.json")); }

const json* PanelTitled(const json& m, const std::string& title) {
  for (const json& p : m["panels"])
    if (p["title"] == title) return &p;
  return nullptr;
}

const json* SeriesOfStyle(const json& panel, const std::string& style) {
  for (const json& s : panel["series"])
    if (s["style"] == style) return &s;
  return nullptr;
}

TEST(DegenerateInputs, LambdaAsteriskSitsOverItsSubjectMarker) {
  const fs::path d = WriteReducedComparison();
  json c = json::parse(datasets::ReadFile(d / "comparison.json"));
  // AC 10 (second trial): ML λ_S p = 0.001; AP λ_L flagged; AC 20 ML p = 0.5.
  c["trials"][1]["lyapunov"]["ml"]["p_s"] = 0.001;
  c["trials"][1]["lyapunov"]["ap"]["significant_l"] = true;
  c["trials"][2]["lyapunov"]["ml"]["p_s"] = 0.5;
  datasets::WriteFileAtomic(d / "comparison.json", c.dump());
  const ReportContent r = BuildReport({DetectResults(d)});
  const Figure* dl = Find(r, "delta_lambda");
  ASSERT_NE(dl, nullptr);
  const json m = Manifest(*dl);
  const json* ps = PanelTitled(m, "Δλ_S, 63 kN/m");
  const json* pl = PanelTitled(m, "Δλ_L, 63 kN/m");
  ASSERT_NE(ps, nullptr);
  ASSERT_NE(pl, nullptr);
  // The AC 10 marker at ML: Δλ_S = 0.2175 - 0.24 = -0.0225 ± 0.002 (negative:
  // the asterisk goes below it, clear of its error bar).
  const json* marker = nullptr;
  for (const json& s : (*ps)["series"])
    if (s["style"] == "error_points" && s["colour"] == "#edb120") marker = &s;
  ASSERT_NE(marker, nullptr);
  EXPECT_NEAR((*marker)["y"][0].get<double>(), 0.2175 - 0.24, 1e-12);
  EXPECT_NEAR((*marker)["err"][0].get<double>(), 0.002, 1e-12);
  const json* stars = SeriesOfStyle(*ps, "stars");
  ASSERT_NE(stars, nullptr);
  ASSERT_EQ((*stars)["x"].size(), 1u);
  EXPECT_DOUBLE_EQ((*stars)["x"][0].get<double>(), (*marker)["x"][0].get<double>());
  EXPECT_LT((*stars)["y"][0].get<double>(), (*marker)["y"][0].get<double>() - 0.002);
  // λ_L: one asterisk, over AP (category 1).
  const json* lstars = SeriesOfStyle(*pl, "stars");
  ASSERT_NE(lstars, nullptr);
  ASSERT_EQ((*lstars)["x"].size(), 1u);
  EXPECT_GT((*lstars)["x"][0].get<double>(), 0.5);
  EXPECT_LT((*lstars)["x"][0].get<double>(), 1.5);
  EXPECT_NE(dl->commands.find("w labels"), std::string::npos);
}

bool HaveGnuplot() { return std::system("gnuplot -V > /dev/null 2>&1") == 0; }

TEST(DegenerateInputs, ReducedComparisonHasNoEmptyLabelsOrColumns) {
  const ReportContent c = BuildReport({DetectResults(WriteReducedComparison())});
  const Figure* mos = Find(c, "mos_bars");
  const Figure* dl = Find(c, "delta_lambda");
  ASSERT_NE(mos, nullptr);
  ASSERT_NE(dl, nullptr);
  // No asterisk (p = 0.59 > 0.05): no asterisk series, no labels element.
  const json mm = Manifest(*mos), dm = Manifest(*dl);
  for (const json& p : mm["panels"]) EXPECT_EQ(SeriesOfStyle(p, "stars"), nullptr);
  EXPECT_EQ(mos->commands.find("w labels"), std::string::npos) << mos->commands;
  // VT λ failed everywhere: nothing is drawn over VT (category 2), ML/AP are.
  bool ml = false, ap = false;
  for (const json& p : dm["panels"])
    for (const json& s : p["series"])
      for (const json& x : s["x"]) {
        EXPECT_LT(x.get<double>(), 1.5) << s.dump();
        ml |= x.get<double>() < 0.5;
        ap |= x.get<double>() > 0.5;
      }
  EXPECT_TRUE(ml);
  EXPECT_TRUE(ap);
  // No element over an empty data file.
  for (const auto& [file, content] : dl->data) EXPECT_FALSE(content.empty()) << file;
  for (const auto& [file, content] : mos->data) EXPECT_FALSE(content.empty()) << file;
}

TEST(DegenerateInputs, OneVariableTuningIsACostCurveOnALinearAxis) {
  const ReportContent c = BuildReport({DetectResults(WriteOneVariableTuning(4))});
  const Figure* h = Find(c, "tuning_history");
  const Figure* l = Find(c, "cost_landscape");
  ASSERT_NE(h, nullptr);
  ASSERT_NE(l, nullptr);
  EXPECT_EQ(h->commands.find("\nset logscale"), std::string::npos);  // a zero cost
  // Three finite costs of four evaluations; x range holds 10..13 and the optimum 12.
  const json m = Manifest(*l);
  EXPECT_EQ(m["panels"][0]["series"][0]["x"].size(), 3u);
  EXPECT_NE(l->commands.find("set xrange [9.85:13.15]"), std::string::npos) << l->commands;
  EXPECT_NE(l->commands.find("set arrow from first 12, graph 0"), std::string::npos);
}

TEST(DegenerateInputs, EveryFigureDrawnInOneGnuplotRun) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed (scripts/setup installs gnuplot-nox)";
  const std::vector<ResultDir> in = {DetectResults(WriteReducedComparison()), DetectResults(WriteOneVariableTuning(4)),
                                     DetectResults(WriteOneVariableTuning(1)), DetectResults(WriteConstantLut())};
  const fs::path out = Root() / "out";
  const ReportContent written = WriteReport(in, out);
  for (const auto& n : written.notes) EXPECT_EQ(n.find("not drawn"), std::string::npos) << n;
  size_t svgs = 0;
  for (const auto& e : fs::directory_iterator(out / "figures")) svgs += e.path().extension() == ".svg";
  EXPECT_EQ(svgs, written.figures.size());
  const std::string md = datasets::ReadFile(out / "report.md");
  EXPECT_EQ(md.find("not drawn"), std::string::npos) << md;
  for (const char* stem : {"delta_lambda", "mos_bars", "tuning_history", "cost_landscape", "lut1_surface", "lut1_coverage", "lut_cv"}) {
    bool found = false;
    for (const auto& e : fs::directory_iterator(out / "figures")) {
      const std::string n = e.path().filename().string();
      if (n.find(stem) != std::string::npos && e.path().extension() == ".svg") found |= fs::file_size(e.path()) > 0;
    }
    EXPECT_TRUE(found) << stem;
  }
  // The inversion grid with no in-range point is a note, not a map.
  EXPECT_NE(md.find("LUT inversion error (lut) skipped"), std::string::npos) << md;
}

TEST(DegenerateInputs, AFigureGnuplotFailsOnIsDroppedWithANote) {
  if (!HaveGnuplot()) GTEST_SKIP() << "gnuplot not installed";
  // A gnuplot that crashes on any script drawing the MOS bars, leaving half
  // an SVG behind as a crashing gnuplot does.
  const fs::path wrapper = Root() / "crashing_gnuplot";
  datasets::WriteFileAtomic(wrapper,
                            "#!/bin/sh\nif grep -q mos_bars \"$1\"; then\n"
                            "  for f in $(grep -o '[0-9]*_mos_bars.svg' \"$1\" | head -n 1); do echo '<svg' > \"$f\"; done\n"
                            "  echo 'Segmentation fault' >&2; exit 139\nfi\nexec gnuplot \"$@\"\n");
  ASSERT_EQ(::chmod(wrapper.c_str(), 0755), 0);
  ReportOptions o;
  o.gnuplot = wrapper.string();
  const fs::path out = Root() / "out_wrapped";
  const ReportContent written = WriteReport({DetectResults(WriteReducedComparison())}, out, o);
  ASSERT_EQ(written.figures.size(), 1u);
  EXPECT_NE(written.figures[0].name.find("delta_lambda"), std::string::npos);
  // Nothing of the failed figure's output stays (its data and script may).
  for (const auto& e : fs::directory_iterator(out / "figures")) {
    const std::string n = e.path().filename().string();
    if (n.find("mos_bars") == std::string::npos) continue;
    EXPECT_NE(e.path().extension(), ".svg") << n;
    EXPECT_NE(e.path().extension(), ".png") << n;
  }
  const std::string md = datasets::ReadFile(out / "report.md");
  EXPECT_NE(md.find("mos_bars not drawn: gnuplot failed (exit status 139)"), std::string::npos) << md;
  EXPECT_NE(md.find("delta_lambda.svg"), std::string::npos);
  EXPECT_EQ(md.find("mos_bars.svg"), std::string::npos);
  // gnuplot missing altogether: the report fails and leaves nothing.
  o.gnuplot = "/nonexistent/gnuplot";
  EXPECT_THROW(WriteReport({DetectResults(WriteReducedComparison())}, Root() / "out_none", o), std::runtime_error);
  EXPECT_FALSE(fs::exists(Root() / "out_none"));
}

}  // namespace
}  // namespace ankletune::reports
