#include "reports/report.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "reports/tables.h"

namespace ankletune::reports {

using nlohmann::json;

bool ReportOptions::IsValid(std::string* error) const {
  if (!(alpha > 0.0 && alpha < 1.0)) {
    if (error) *error = "alpha = " + std::to_string(alpha) + " (expected 0 < alpha < 1)";
    return false;
  }
  if (gnuplot.empty()) {
    if (error) *error = "gnuplot: empty program name";
    return false;
  }
  return true;
}

std::string ControllerColour(const std::string& controller, const std::vector<std::string>& all) {
  static const char* kPalette[] = {"#000000", "#0072b2", "#d55e00", "#009e73", "#cc79a7", "#e69f00", "#56b4e9", "#f0e442"};
  std::vector<std::string> sorted(all);
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  const auto it = std::find(sorted.begin(), sorted.end(), controller);
  const size_t i = it == sorted.end() ? 0 : static_cast<size_t>(it - sorted.begin());
  return kPalette[i % (sizeof(kPalette) / sizeof(kPalette[0]))];
}

namespace {

bool IsNum(const json& j) { return j.is_number(); }

std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

const json* Path(const json& j, std::initializer_list<const char*> keys) {
  const json* p = &j;
  for (const char* k : keys) {
    if (!p->is_object() || !p->contains(k)) return nullptr;
    p = &(*p)[k];
  }
  return p;
}

std::string AnalysisController(const json& a) {
  const json* c = Path(a, {"session", "controller"});
  std::string name = c && c->is_string() ? c->get<std::string>() : "?";
  const json* k = Path(a, {"session", "k_d_nm_per_deg"});
  if (k && IsNum(*k)) name += " " + Fmt(k->get<double>());
  return name;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Text shown as written inside gnuplot's enhanced mode (which the terminals
// use for λ_S subscripts): a file name such as tc_63 must not turn into a
// subscript. In a single-quoted string one backslash escapes a control char.
std::string Literal(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '_' || c == '^' || c == '{' || c == '}' || c == '@' || c == '&' || c == '~') out += '\\';
    out += c;
  }
  return out;
}

std::string Join(const std::vector<std::string>& parts, const char* sep = ", ") {
  std::string out;
  for (size_t i = 0; i < parts.size(); ++i) out += (i ? sep : "") + parts[i];
  return out;
}

// Grouped bars (gnuplot's clustered histogram) with asterisks. gnuplot
// cannot take every degenerate table: a column with no finite value is an
// error ("No valid points in histogram") and a `with labels` element over a
// file without a finite point crashes gnuplot 5.4 (exit 139) when other
// elements are plotted. So all-NaN series are dropped and the asterisk
// element is only added when there is an asterisk to draw.
struct Bars {
  struct Series {
    std::string title, colour;
  };
  std::vector<Series> series;
  std::vector<std::string> groups;
  std::vector<std::vector<double>> values;  // [group][series]
  std::vector<std::vector<bool>> stars;

  void Add(const std::string& group, const std::vector<double>& v, const std::vector<bool>& star) {
    bool any = false;
    for (double x : v) any |= std::isfinite(x);
    if (!any) return;
    groups.push_back(group);
    values.push_back(v);
    stars.push_back(star);
  }

  // Fills f.data and f.commands; false when nothing can be drawn.
  bool Build(Figure* f, const std::string& setup, const std::string& xtic_options) const {
    std::vector<size_t> kept;
    double max_abs = 0.0;
    for (size_t s = 0; s < series.size(); ++s) {
      bool any = false;
      for (const auto& row : values) {
        if (std::isfinite(row[s])) {
          any = true;
          max_abs = std::max(max_abs, std::fabs(row[s]));
        }
      }
      if (any) kept.push_back(s);
    }
    if (kept.empty()) return false;
    std::string d, st;
    // Bar k of n in cluster g is centred at g + (k - (n - 1) / 2) / (n + gap), gap 1.
    const double n = static_cast<double>(kept.size());
    const double lift = max_abs > 0.0 ? 0.04 * max_abs : 0.04;
    for (size_t g = 0; g < groups.size(); ++g) {
      d += std::to_string(g);
      for (size_t k = 0; k < kept.size(); ++k) {
        const double v = values[g][kept[k]];
        d += " " + (std::isfinite(v) ? Fmt(v) : std::string("NaN"));
        if (std::isfinite(v) && kept[k] < stars[g].size() && stars[g][kept[k]])
          st += Fmt(g + (k - (n - 1.0) / 2.0) / (n + 1.0)) + " " + Fmt(v >= 0 ? v + lift : v - 2.5 * lift) + "\n";
      }
      d += "\n";
    }
    f->data[f->name + ".dat"] = d;
    std::vector<std::string> xt;
    for (size_t i = 0; i < groups.size(); ++i) xt.push_back(GnuplotQuote(Literal(groups[i])) + " " + std::to_string(i));
    std::vector<std::string> elems;
    for (size_t k = 0; k < kept.size(); ++k)
      elems.push_back((k == 0 ? "'" + f->name + ".dat'" : std::string("''")) + " u " + std::to_string(k + 2) + " t " +
                      GnuplotQuote(series[kept[k]].title) + " lc rgb '" + series[kept[k]].colour + "'");
    if (!st.empty()) {
      f->data[f->name + "_stars.dat"] = st;
      elems.push_back("'" + f->name + "_stars.dat' u 1:2:(\"*\") w labels font ',16' notitle");
    }
    f->commands = "set style data histogram\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
                  "set key outside right\n" + setup + "set xtics (" + Join(xt) + ") " + xtic_options + "\nplot " +
                  Join(elems) + "\n";
    return true;
  }
};

// Finite numbers of a JSON array (NaN for anything else), or empty.
std::vector<double> Numbers(const json* a) {
  std::vector<double> v;
  if (!a || !a->is_array()) return v;
  for (const json& e : *a) v.push_back(IsNum(e) ? e.get<double>() : kNaN);
  return v;
}

bool AllPositive(const std::vector<double>& v) {
  for (double x : v)
    if (!(x > 0.0)) return false;
  return !v.empty();
}

struct Builder {
  const ReportOptions& options;
  std::vector<std::string> controllers;
  ReportContent content;
  int index = 0;

  std::string Name(const std::string& stem) { return std::to_string(++index) + "_" + stem; }
  void Skip(const std::string& what, const std::string& why) { content.notes.push_back(what + " skipped: " + why); }

  void Analysis(const ResultDir& r) {
    const json& a = r.analysis;
    const std::string ctl = AnalysisController(a);
    const std::string col = ControllerColour(ctl, controllers);
    const std::string src = r.path.filename().string();
    // Moment-angle: stance solid, swing dashed, markers at FS, 20 %, 85 % stance.
    const json* mc = Path(a, {"mean_curves"});
    if (mc && Path(*mc, {"ankle_angle_deg", "mean"}) && Path(*mc, {"ankle_moment_nm", "mean"})) {
      const json& q = (*mc)["ankle_angle_deg"]["mean"];
      const json& m = (*mc)["ankle_moment_nm"]["mean"];
      const json& pct = (*mc)["cycle_pct"];
      const double stance_end = mc->value("stance_end_pct", 60.0);
      std::string st, sw, mk;
      for (size_t i = 0; i < q.size() && i < m.size() && i < pct.size(); ++i) {
        if (!IsNum(q[i]) || !IsNum(m[i]) || !IsNum(pct[i])) continue;
        const double p = pct[i].get<double>();
        const std::string row = Fmt(q[i].get<double>()) + " " + Fmt(m[i].get<double>()) + "\n";
        if (p <= stance_end) st += row;
        if (p >= stance_end) sw += row;
      }
      for (double f : {0.0, 0.2, 0.85}) {
        const double target = f * stance_end;
        size_t best = 0;
        for (size_t i = 0; i < pct.size(); ++i)
          if (IsNum(pct[i]) && (!IsNum(pct[best]) || std::fabs(pct[i].get<double>() - target) < std::fabs(pct[best].get<double>() - target))) best = i;
        if (best < q.size() && best < m.size() && IsNum(q[best]) && IsNum(m[best]))
          mk += Fmt(q[best].get<double>()) + " " + Fmt(m[best].get<double>()) + "\n";
      }
      if (st.empty()) Skip("Moment-angle curve (" + src + ")", "no finite stance points in mean_curves");
      if (!st.empty()) {
        Figure f;
        f.name = Name("moment_angle");
        f.caption = "Ankle moment against angle, " + ctl + " (" + src + "): solid stance, dashed swing, markers at foot strike, 20 % and 85 % of stance.";
        f.data[f.name + "_stance.dat"] = st;
        f.data[f.name + "_swing.dat"] = sw;
        f.data[f.name + "_markers.dat"] = mk;
        // An element over an empty file makes gnuplot fail: leave it out.
        std::string plot = "plot '" + f.name + "_stance.dat' w l lw 2 dt 1 lc rgb '" + col + "' title " + GnuplotQuote(Literal(ctl) + " stance");
        if (!sw.empty()) plot += ", '" + f.name + "_swing.dat' w l lw 2 dt 2 lc rgb '" + col + "' title 'swing'";
        if (!mk.empty()) plot += ", '" + f.name + "_markers.dat' w p pt 7 ps 1.2 lc rgb '" + col + "' title 'FS, 20 %, 85 %'";
        if (sw.empty()) f.data.erase(f.name + "_swing.dat");
        if (mk.empty()) f.data.erase(f.name + "_markers.dat");
        f.commands = "set xlabel 'ankle angle [deg]'\nset ylabel 'ankle moment [N·m]'\nset key top left\n" + plot + "\n";
        content.figures.push_back(f);
      }
    } else {
      Skip("Moment-angle curve (" + src + ")", "analysis.json has no mean_curves");
    }
    // Quasi-stiffness over 20-85 % of stance with CI band and dashed K_d.
    const json* qs = Path(a, {"quasi_stiffness", "curve"});
    if (qs && qs->is_array() && !qs->empty()) {
      std::string d;
      for (const json& p : *qs) {
        if (!p.is_object() || !IsNum(p.value("stance_pct", json())) || !IsNum(p.value("value", json()))) continue;
        const double v = p["value"].get<double>();
        d += Fmt(p["stance_pct"].get<double>()) + " " + Fmt(v) + " " +
             Fmt(IsNum(p.value("ci_low", json())) ? p["ci_low"].get<double>() : v) + " " +
             Fmt(IsNum(p.value("ci_high", json())) ? p["ci_high"].get<double>() : v) + "\n";
      }
      if (!d.empty()) {
        Figure f;
        f.name = Name("quasi_stiffness");
        f.caption = "Quasi-stiffness over 20-85 % of stance, " + ctl + " (" + src + "), with its confidence band; dashed line: K_d.";
        f.data[f.name + ".dat"] = d;
        std::string plot = "set xlabel 'stance [%]'\nset ylabel 'quasi-stiffness [N·m/deg]'\nset xrange [20:85]\nset key top left\n"
                           "plot '" + f.name + ".dat' u 1:3:4 w filledcurves fs transparent solid 0.2 lc rgb '" + col + "' title '95 % CI', "
                           "'' u 1:2 w l lw 2 lc rgb '" + col + "' title " + GnuplotQuote(Literal(ctl));
        const json* kd = Path(a, {"session", "k_d_nm_per_deg"});
        if (kd && IsNum(*kd)) plot += ", " + Fmt(kd->get<double>()) + " w l dt 2 lw 1.5 lc rgb '" + col + "' title 'K_d'";
        f.commands = plot + "\n";
        content.figures.push_back(f);
      } else {
        Skip("Quasi-stiffness (" + src + ")", "no finite points in quasi_stiffness.curve");
      }
    } else {
      Skip("Quasi-stiffness (" + src + ")", "analysis.json has no quasi_stiffness.curve");
    }
    // Phase portrait: all cycles faint, mean bold.
    const json* pp = Path(a, {"phase_portrait", "cycles"});
    if (pp && pp->is_array() && !pp->empty() && Path(a, {"phase_portrait", "mean", "angle_deg"})) {
      std::string cyc, mean;
      for (const json& c : *pp) {
        const json* q = Path(c, {"angle_deg"});
        const json* v = Path(c, {"velocity_deg_per_s"});
        if (!q || !v) continue;
        for (size_t i = 0; i < q->size() && i < v->size(); ++i)
          if (IsNum((*q)[i]) && IsNum((*v)[i])) cyc += Fmt((*q)[i].get<double>()) + " " + Fmt((*v)[i].get<double>()) + "\n";
        cyc += "\n";
      }
      const json* mq = Path(a, {"phase_portrait", "mean", "angle_deg"});
      const json* mv = Path(a, {"phase_portrait", "mean", "velocity_deg_per_s"});
      for (size_t i = 0; mq && mv && mq->is_array() && mv->is_array() && i < mq->size() && i < mv->size(); ++i)
        if (IsNum((*mq)[i]) && IsNum((*mv)[i])) mean += Fmt((*mq)[i].get<double>()) + " " + Fmt((*mv)[i].get<double>()) + "\n";
      const bool has_cycles = cyc.find_first_not_of('\n') != std::string::npos;
      if (!has_cycles && mean.empty()) {
        Skip("Phase portrait (" + src + ")", "no finite samples in phase_portrait");
      } else {
        Figure f;
        f.name = Name("phase_portrait");
        f.caption = "Ankle phase portrait, " + ctl + " (" + src + "): every kept cycle faint, the mean orbit bold.";
        std::vector<std::string> elems;
        if (has_cycles) {
          f.data[f.name + "_cycles.dat"] = cyc;
          elems.push_back("'" + f.name + "_cycles.dat' w l lw 0.5 lc rgb '#b0b0b0'");
        }
        if (!mean.empty()) {
          f.data[f.name + "_mean.dat"] = mean;
          elems.push_back("'" + f.name + "_mean.dat' w l lw 3 lc rgb '" + col + "' title " + GnuplotQuote(Literal(ctl) + " mean"));
        }
        f.commands = "set xlabel 'ankle angle [deg]'\nset ylabel 'ankle velocity [deg/s]'\nplot " + Join(elems) + "\n";
        content.figures.push_back(f);
      }
    } else {
      Skip("Phase portrait (" + src + ")", "analysis.json has no phase_portrait cycles");
    }
  }

  // λ marks in tables and bars: the comparison's rank-sum p (p_s / p_l)
  // against the report's alpha, else its own significant_s / significant_l.
  bool Significant(const json* l, const std::string& w) const {
    if (!l) return false;
    const std::string pk = "p_" + w, sk = "significant_" + w;
    const json* p = Path(*l, {pk.c_str()});
    if (p && IsNum(*p)) return p->get<double>() < options.alpha;
    const json* f = Path(*l, {sk.c_str()});
    return f && f->is_boolean() && f->get<bool>();
  }

  // Divergence curves (Rosenstein: mean ln distance of neighbour pairs
  // against time, paper Methods eqs. 4-5) per direction, one curve with its
  // SD band per analysed trial in the controller's colour, and the two
  // least-squares lines whose slopes are λ_S and λ_L over their ranges.
  void Divergence(const std::vector<ResultDir>& results) {
    static const char* kDirs[3] = {"ml", "ap", "vt"};
    static const char* kDirNames[3] = {"ML", "AP", "VT"};
    for (int d = 0; d < 3; ++d) {
      Figure f;
      f.name = Name(std::string("divergence_") + kDirs[d]);
      std::vector<std::string> bands, curves, fits;
      std::vector<std::string> missing;
      int trial = 0;
      for (const ResultDir& r : results) {
        if (!r.Has(ResultKind::kAnalysis)) continue;
        const std::string src = r.path.filename().string();
        const json* dv = Path(r.analysis, {"lyapunov", kDirs[d], "divergence"});
        const std::vector<double> t = Numbers(dv ? Path(*dv, {"time_strides"}) : nullptr);
        const std::vector<double> mean = Numbers(dv ? Path(*dv, {"mean_ln_distance"}) : nullptr);
        const std::vector<double> sd = Numbers(dv ? Path(*dv, {"sd_ln_distance"}) : nullptr);
        std::string curve;
        bool band = sd.size() == mean.size();
        for (size_t i = 0; i < t.size() && i < mean.size(); ++i) {
          if (!std::isfinite(t[i]) || !std::isfinite(mean[i])) continue;
          const double s = band && std::isfinite(sd[i]) ? sd[i] : 0.0;
          curve += Fmt(t[i]) + " " + Fmt(mean[i]) + " " + Fmt(mean[i] - s) + " " + Fmt(mean[i] + s) + "\n";
        }
        if (curve.empty()) {
          missing.push_back(src);
          continue;
        }
        ++trial;
        const std::string ctl = AnalysisController(r.analysis);
        const std::string col = ControllerColour(ctl, controllers);
        const std::string stem = f.name + "_t" + std::to_string(trial);
        f.data[stem + ".dat"] = curve;
        if (band) bands.push_back("'" + stem + ".dat' u 1:3:4 w filledcurves fs transparent solid 0.15 noborder lc rgb '" + col + "'");
        std::string title = Literal(ctl + " (" + src + ")");
        // Each fit line spans its own stride range: two points of s t + c.
        struct FitStyle {
          const char* key;
          const char* label;
          const char* dash;
        };
        for (const FitStyle& fs : {FitStyle{"short_fit", "λ_S", "2"}, FitStyle{"long_fit", "λ_L", "3"}}) {
          const json* fit = Path(*dv, {fs.key});
          if (!fit) continue;
          const double a = IsNum(fit->value("from_strides", json())) ? (*fit)["from_strides"].get<double>() : kNaN;
          const double b = IsNum(fit->value("to_strides", json())) ? (*fit)["to_strides"].get<double>() : kNaN;
          const double slope = IsNum(fit->value("slope", json())) ? (*fit)["slope"].get<double>() : kNaN;
          const double c = IsNum(fit->value("intercept", json())) ? (*fit)["intercept"].get<double>() : kNaN;
          if (!(std::isfinite(a) && std::isfinite(b) && std::isfinite(slope) && std::isfinite(c) && b > a)) continue;
          char buf[64];
          // A slope that rounds to zero is shown as 0.000, not -0.000.
          const double shown = std::fabs(slope) < 5e-4 ? 0.0 : slope;
          std::snprintf(buf, sizeof(buf), " %s = %.3f", fs.label, shown);
          title += buf;
          const std::string file = stem + "_" + fs.key + ".dat";
          f.data[file] = Fmt(a) + " " + Fmt(slope * a + c) + "\n" + Fmt(b) + " " + Fmt(slope * b + c) + "\n";
          fits.push_back("'" + file + "' w l lw 2.5 dt " + fs.dash + " lc rgb '" + col + "'");
        }
        if (title.find("λ_") != std::string::npos) title += " /stride";
        curves.push_back("'" + stem + ".dat' u 1:2 w l lw 1.5 lc rgb '" + col + "' title " + GnuplotQuote(title));
      }
      for (const std::string& m : missing)
        Skip(std::string("Divergence curve ") + kDirNames[d] + " (" + m + ")",
             std::string("analysis.json has no lyapunov.") + kDirs[d] + ".divergence curve");
      if (curves.empty()) {
        --index;
        continue;
      }
      f.caption = std::string("Divergence curves, ") + kDirNames[d] +
                  ": mean ln distance of nearest-neighbour pairs (band ± 1 SD) per trial; the λ_S fit dashed "
                  "and the λ_L fit dotted over their stride ranges, slopes in the key [1/stride].";
      std::vector<std::string> elems(bands);
      elems.insert(elems.end(), curves.begin(), curves.end());
      elems.insert(elems.end(), fits.begin(), fits.end());
      f.height_px = 520;
      f.commands = "set xlabel 'time [strides]'\nset ylabel '⟨ln d⟩'\nset key bottom right font ',9'\nplot " + Join(elems) + "\n";
      content.figures.push_back(f);
    }
  }

  void Comparison(const ResultDir& r) {
    const json& c = r.comparison;
    const std::string src = r.path.filename().string();
    // Δλ per direction by subject and controller: grouped bars, * where the
    // rank-sum test against TC has p < alpha.
    Bars dl;
    dl.series = {{"ML λ_S", "#0072b2"}, {"ML λ_L", "#56b4e9"}, {"AP λ_S", "#d55e00"},
                 {"AP λ_L", "#e69f00"}, {"VT λ_S", "#009e73"}, {"VT λ_L", "#8fd9b6"}};
    if (c["trials"].is_array()) {
      for (const json& t : c["trials"]) {
        if (t.value("is_baseline", false)) continue;
        std::vector<double> v;
        std::vector<bool> star;
        for (const char* dir : {"ml", "ap", "vt"}) {
          for (const char* w : {"s", "l"}) {
            const json* d = Path(t, {"lyapunov", dir, ("delta_lambda_" + std::string(w)).c_str()});
            v.push_back(d && IsNum(*d) ? d->get<double>() : kNaN);
            star.push_back(Significant(Path(t, {"lyapunov", dir}), w));
          }
        }
        dl.Add(t.value("subject", "") + " " + t.value("controller", ""), v, star);
      }
    }
    Figure f;
    f.name = Name("delta_lambda");
    f.caption = "Δλ = λ(AC) − λ(TC) per direction, by subject and controller (" + src + "); negative = more stable; * = p < " +
                Fmt(options.alpha) + " against TC.";
    if (dl.Build(&f, "set ylabel 'Δλ [1/stride]'\nset xzeroaxis\n", "rotate by -30")) {
      content.figures.push_back(f);
    } else {
      index--;
      Skip("Δλ bars (" + src + ")", "no trial with a finite Δλ");
    }
    // MOS bars per side with significance asterisks (from the averages).
    Bars mos;
    mos.series = {{"ML left", "#0072b2"}, {"AP left", "#56b4e9"}, {"ML right", "#d55e00"}, {"AP right", "#e69f00"}};
    const json& rows = c.contains("averages") && c["averages"].is_array() ? c["averages"] : c["trials"];
    if (rows.is_array()) {
      for (const json& a : rows) {
        std::vector<double> v;
        std::vector<bool> star;
        for (const char* side : {"left", "right"}) {
          for (const char* k : {"ml_mm", "ap_mm"}) {
            const json* m = Path(a, {"mos", side, k, "mean"});
            const json* p = Path(a, {"mos", side, k, "p"});
            v.push_back(m && IsNum(*m) ? m->get<double>() : kNaN);
            star.push_back(p && IsNum(*p) && p->get<double>() < options.alpha);
          }
        }
        mos.Add(a.value("controller", "") + " " + a.value("terrain", ""), v, star);
      }
    }
    Figure m;
    m.name = Name("mos_bars");
    m.caption = "MOS_ML and MOS_AP per side, averaged across subjects (" + src + "); * = p < " + Fmt(options.alpha) + " against TC.";
    if (mos.Build(&m, "set ylabel 'MOS [mm]'\nset yrange [0:*]\n", "")) {
      content.figures.push_back(m);
    } else {
      index--;
      Skip("MOS bars (" + src + ")", "no margins in the comparison");
    }
    for (const Table& t : ComparisonTables(c, options.alpha)) {
      content.markdown += MarkdownTable(t) + "\n";
      content.tables_html += HtmlTable(t);
    }
  }

  void Lut(const ResultDir& r) {
    const std::string src = r.path.filename().string();
    // Axes are stored as {min, step, count} (ident/lut.h) or as node lists.
    auto axis = [](const json* a) {
      std::vector<double> v;
      if (a && a->is_array()) {
        for (const json& e : *a) if (e.is_number()) v.push_back(e.get<double>());
      } else if (a && a->is_object() && IsNum(a->value("min", json())) && IsNum(a->value("step", json())) &&
                 a->value("count", json()).is_number_integer()) {
        for (int i = 0; i < (*a)["count"].get<int>(); ++i)
          v.push_back((*a)["min"].get<double>() + i * (*a)["step"].get<double>());
      }
      return v;
    };
    const std::vector<double> xs = axis(Path(r.lut, {"lut1", "x"}));
    const std::vector<double> ys = axis(Path(r.lut, {"lut1", "y"}));
    const json* mnm = Path(r.lut, {"lut1", "moment_nm"});
    // pm3d needs at least two rows and two columns.
    if (xs.size() < 2 || ys.size() < 2 || !mnm || mnm->size() != xs.size() * ys.size()) {
      Skip("LUT1 maps (" + src + ")", "lut.json has no lut1 grid of x.count × y.count (≥ 2 × 2) values");
      return;
    }
    auto grid = [&](const char* field) {
      const json* v = Path(r.lut, {"lut1", field});
      if (!v || v->size() != xs.size() * ys.size()) return std::string();
      std::string d;
      for (size_t ix = 0; ix < xs.size(); ++ix) {
        for (size_t iy = 0; iy < ys.size(); ++iy) {
          const json& e = (*v)[ix * ys.size() + iy];
          const double val = e.is_boolean() ? (e.get<bool>() ? 1.0 : 0.0) : (IsNum(e) ? e.get<double>() : std::numeric_limits<double>::quiet_NaN());
          d += Fmt(xs[ix]) + " " + Fmt(ys[iy]) + " " + (std::isfinite(val) ? Fmt(val) : "NaN") + "\n";
        }
        d += "\n";
      }
      return d;
    };
    const std::string xl = "set xlabel 'motor position [mm]'\nset ylabel 'ankle angle [deg]'\n";
    auto map = [&](const char* field, const std::string& stem, const std::string& caption, const std::string& cb) {
      const std::string d = grid(field);
      if (d.empty()) {
        Skip(caption, std::string("lut1.") + field + " missing");
        return;
      }
      Figure f;
      f.name = Name(stem);
      f.caption = caption + " (" + src + ").";
      f.data[f.name + ".dat"] = d;
      f.commands = xl + "set view map\nset cblabel '" + cb + "'\nset palette defined (0 '#f7fbff', 1 '#6baed6', 2 '#08306b')\n"
                   "splot '" + f.name + ".dat' u 1:2:3 w pm3d\n";
      content.figures.push_back(f);
    };
    {
      Figure f;
      f.name = Name("lut1_surface");
      f.caption = "LUT1: ankle moment over motor position and ankle angle (" + src + ").";
      f.data[f.name + ".dat"] = grid("moment_nm");
      f.commands = xl + "set zlabel 'moment [N·m]' rotate\nset view 60,30\nset hidden3d\nsplot '" + f.name + ".dat' u 1:2:3 w l lc rgb '#0072b2'\n";
      content.figures.push_back(f);
    }
    map("std_err_nm", "lut1_residual", "LUT1 residual (standard error of each node)", "N·m");
    map("covered", "lut1_coverage", "LUT1 coverage (1 = node supported by sweep data)", "covered");
    const json* cv = Path(r.fit_report, {"cv_curve"});
    if (cv && cv->is_array() && !cv->empty()) {
      std::string d;
      for (const json& p : *cv) {
        // The weight axis is logarithmic: a weight of 0 (no smoothing) has no place on it.
        if (p.is_object() && IsNum(p.value("smoothness_weight", json())) && IsNum(p.value("cv_rms_nm", json())) &&
            p["smoothness_weight"].get<double>() > 0.0)
          d += Fmt(p["smoothness_weight"].get<double>()) + " " + Fmt(p["cv_rms_nm"].get<double>()) + "\n";
      }
      if (!d.empty()) {
        Figure f;
        f.name = Name("lut_cv");
        f.caption = "Cross-validated fit error against smoothness weight (" + src + ").";
        f.data[f.name + ".dat"] = d;
        f.commands = "set logscale x\nset xlabel 'smoothness weight'\nset ylabel 'CV rms [N·m]'\nplot '" + f.name + ".dat' w lp pt 7 lc rgb '#0072b2'\n";
        content.figures.push_back(f);
      }
    }
    // LUT3 round trip (ident/fit_report_inversion.h): motor position the
    // device recovers minus the true root of S = M, over LUT3's domain.
    const json* ie = Path(r.fit_report, {"inversion_error"});
    const std::vector<double> qa = axis(ie ? Path(*ie, {"ankle_angle_deg"}) : nullptr);
    const std::vector<double> ma = axis(ie ? Path(*ie, {"moment_nm"}) : nullptr);
    const std::vector<double> pe = Numbers(ie ? Path(*ie, {"position_err_mm"}) : nullptr);
    const std::vector<double> me = Numbers(ie ? Path(*ie, {"moment_err_nm"}) : nullptr);
    size_t finite = 0;
    for (double v : pe) finite += std::isfinite(v);
    const json* inv = Path(r.fit_report, {"inversion_max_err_nm"});
    const std::string max_text = inv && IsNum(*inv) ? "; max round-trip moment error " + Fmt(inv->get<double>()) + " N·m" : "";
    if (ie && qa.size() >= 2 && ma.size() >= 2 && pe.size() == qa.size() * ma.size() && me.size() == pe.size() && finite > 0) {
      Figure f;
      f.name = Name("lut_inversion_error");
      f.caption = "LUT3 inversion error (" + src + "): motor position recovered by LUT3 (cubic, as on the device) minus the "
                  "true root of S(x, q) = M, on LUT3's nodes and midpoints; white = root outside the fitted motor range" + max_text + ".";
      std::string d;
      double lo = 0.0, hi = 0.0;
      for (size_t i = 0; i < qa.size(); ++i) {
        for (size_t j = 0; j < ma.size(); ++j) {
          const double v = pe[i * ma.size() + j];
          if (std::isfinite(v)) {
            lo = std::min(lo, v);
            hi = std::max(hi, v);
          }
          d += Fmt(qa[i]) + " " + Fmt(ma[j]) + " " + (std::isfinite(v) ? Fmt(v) : "NaN") + "\n";
        }
        d += "\n";
      }
      // A symmetric colour range keeps zero white-blue neutral; an all-zero
      // error would be an empty range, which gnuplot only warns about but
      // which says nothing: widen it.
      const double span = std::max({std::fabs(lo), std::fabs(hi), 1e-6});
      f.data[f.name + ".dat"] = d;
      f.commands = "set xlabel 'ankle angle [deg]'\nset ylabel 'moment [N·m]'\nset view map\nset cblabel 'position error [mm]'\n"
                   "set cbrange [" + Fmt(-span) + ":" + Fmt(span) + "]\n"
                   "set palette defined (0 '#b2182b', 1 '#f7f7f7', 2 '#2166ac')\n"
                   "splot '" + f.name + ".dat' u 1:2:3 w pm3d\n";
      content.figures.push_back(f);
    } else if (inv && IsNum(*inv)) {
      content.notes.push_back("LUT inversion error (" + src + "): max " + Fmt(inv->get<double>()) +
                              " N·m (fit_report.json has no inversion_error grid to plot)");
    } else {
      Skip("LUT inversion error (" + src + ")", "fit_report.json missing or without inversion_error / inversion_max_err_nm");
    }
  }

  void Tuning(const ResultDir& r) {
    const std::string src = r.path.filename().string();
    int run_no = 0;
    if (!r.tuning["runs"].is_array()) {
      Skip("Tuning figures (" + src + ")", "result.json 'runs' is not an array");
      return;
    }
    for (const json& run : r.tuning["runs"]) {
      ++run_no;
      const std::string where = src + " run " + std::to_string(run_no);
      const json* h = Path(run, {"history"});
      if (!h || !h->is_array() || h->empty()) {
        Skip("Tuning history (" + where + ")", "empty history");
        continue;
      }
      std::vector<std::string> vars;
      const json* opt = Path(run, {"optimum"});
      if (opt && opt->is_object())
        for (auto it = opt->begin(); it != opt->end(); ++it)
          if (IsNum(it.value())) vars.push_back(it.key());
      std::string d, pts;
      std::vector<double> costs, pt_costs, pt_x;
      double best = std::numeric_limits<double>::infinity();
      for (const json& e : *h) {
        if (!e.is_object() || !IsNum(e.value("cost", json())) || !IsNum(e.value("index", json()))) continue;
        const double cst = e["cost"].get<double>();
        if (!std::isfinite(cst)) continue;
        best = std::min(best, cst);
        costs.push_back(cst);
        d += Fmt(e["index"].get<double>()) + " " + Fmt(cst) + " " + Fmt(best) + "\n";
        bool have = !vars.empty();
        std::string row;
        for (size_t v = 0; v < vars.size() && v < 2; ++v) {
          have &= IsNum(e.value(vars[v], json()));
          if (have) row += Fmt(e[vars[v]].get<double>()) + " ";
        }
        if (have) {
          pts += row + Fmt(cst) + "\n";
          pt_costs.push_back(cst);
          pt_x.push_back(e[vars[0]].get<double>());
        }
      }
      if (d.empty()) {
        Skip("Tuning history (" + where + ")", "no evaluation with a finite cost");
        continue;
      }
      // A log axis cannot show a zero or negative cost: linear then.
      const bool log_cost = AllPositive(costs);
      Figure f;
      f.name = Name("tuning_history");
      f.caption = "Tuning history (" + where + "): cost per evaluation and best so far.";
      f.data[f.name + ".dat"] = d;
      f.commands = std::string("set xlabel 'evaluation'\nset ylabel 'cost J'\n") + (log_cost ? "set logscale y\n" : "") +
                   "set key top right\n"
                   "plot '" + f.name + ".dat' u 1:2 w p pt 7 lc rgb '#0072b2' t 'evaluation', '' u 1:3 w steps lw 2 lc rgb '#d55e00' t 'best so far'\n";
      content.figures.push_back(f);
      if (pts.empty()) {
        Skip("Cost landscape (" + where + ")", "no evaluated point carries the tuned variables");
      } else if (vars.size() == 1) {
        // One tuned variable: the landscape is the cost against it.
        Figure g;
        g.name = Name("cost_landscape");
        g.caption = "Cost landscape around the optimum (" + where + "): cost of each evaluated " + vars[0] + "; cross = optimum.";
        g.data[g.name + ".dat"] = pts;
        // The optimum as a vertical marker (its cost may not be in the
        // history); the x range holds it and never collapses to a point.
        const double xo = (*opt)[vars[0]].get<double>();
        double x_lo = xo, x_hi = xo;
        for (double x : pt_x) {
          x_lo = std::min(x_lo, x);
          x_hi = std::max(x_hi, x);
        }
        const double pad = x_hi > x_lo ? 0.05 * (x_hi - x_lo) : 0.05 * std::max(std::fabs(xo), 1.0);
        g.commands = "set xlabel " + GnuplotQuote(vars[0]) + " noenhanced\nset ylabel 'cost J'\n" + (AllPositive(pt_costs) ? "set logscale y\n" : "") +
                     "set xrange [" + Fmt(x_lo - pad) + ":" + Fmt(x_hi + pad) + "]\n" +
                     "set arrow from first " + Fmt((*opt)[vars[0]].get<double>()) + ", graph 0 to first " +
                     Fmt((*opt)[vars[0]].get<double>()) + ", graph 1 nohead dt 2 lw 2 lc rgb '#d55e00'\n"
                     "plot '" + g.name + ".dat' u 1:2 w p pt 7 ps 1.4 lc rgb '#0072b2' t 'evaluation', "
                     "NaN w l dt 2 lw 2 lc rgb '#d55e00' t 'optimum'\n";
        content.figures.push_back(g);
      } else {
        Figure g;
        g.name = Name("cost_landscape");
        g.caption = "Cost landscape around the optimum (" + where + "): evaluated points coloured by cost; cross = optimum.";
        g.data[g.name + ".dat"] = pts;
        g.data[g.name + "_opt.dat"] = Fmt((*opt)[vars[0]].get<double>()) + " " + Fmt((*opt)[vars[1]].get<double>()) + "\n";
        g.commands = "set xlabel " + GnuplotQuote(vars[0]) + " noenhanced\nset ylabel " + GnuplotQuote(vars[1]) + " noenhanced\nset cblabel 'cost J'\n" +
                     (AllPositive(pt_costs) ? "set logscale cb\n" : "") +
                     "set palette defined (0 '#08306b', 1 '#6baed6', 2 '#fee391')\n"
                     "plot '" + g.name + ".dat' u 1:2:3 w p pt 7 ps 1.4 lc palette, '" + g.name + "_opt.dat' w p pt 2 ps 3 lw 3 lc rgb '#d55e00' t 'optimum'\n";
        content.figures.push_back(g);
      }
      if (run.contains("cost") && run["cost"].is_object()) {
        Table t{"Tuning cost (" + where + ")", {"setting", "cost J"}, {}};
        for (auto it = run["cost"].begin(); it != run["cost"].end(); ++it)
          if (IsNum(it.value())) t.rows.push_back({it.key(), MarkedCell(it.value().get<double>(), false, kNaN, options.alpha, 4)});
        Table o{"Optimum (" + where + ")", {"variable", "value"}, {}};
        for (const auto& v : vars) o.rows.push_back({v, MarkedCell((*opt)[v].get<double>(), false, kNaN, options.alpha, 3)});
        content.markdown += MarkdownTable(o) + "\n" + MarkdownTable(t) + "\n";
        content.tables_html += HtmlTable(o) + HtmlTable(t);
      }
    }
  }
};

std::string Base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned n = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += k[(n >> 18) & 63]; out += k[(n >> 12) & 63]; out += k[(n >> 6) & 63]; out += k[n & 63];
  }
  if (i + 1 == in.size()) {
    const unsigned n = static_cast<unsigned char>(in[i]) << 16;
    out += k[(n >> 18) & 63]; out += k[(n >> 12) & 63]; out += "==";
  } else if (i + 2 == in.size()) {
    const unsigned n = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += k[(n >> 18) & 63]; out += k[(n >> 12) & 63]; out += k[(n >> 6) & 63]; out += '=';
  }
  return out;
}

std::string Html(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;"; else if (c == '>') o += "&gt;"; else if (c == '&') o += "&amp;"; else o += c;
  }
  return o;
}

// Above this an SVG is inlined as its PNG instead (see WriteReport).
constexpr size_t kMaxInlineSvgBytes = 150 * 1024;

// gnuplot's SVG starts with an XML prolog and DOCTYPE that may not appear
// inside HTML: keep from <svg on.
std::string InlineSvg(const std::string& svg) {
  const size_t p = svg.find("<svg");
  return p == std::string::npos ? std::string() : svg.substr(p);
}

}  // namespace

ReportContent BuildReport(const std::vector<ResultDir>& results, const ReportOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw datasets::InputError("report options: " + error);
  Builder b{options, {}, {}, 0};
  for (const ResultDir& r : results) {
    if (r.Has(ResultKind::kAnalysis)) b.controllers.push_back(AnalysisController(r.analysis));
    if (r.Has(ResultKind::kComparison))
      for (const json& t : r.comparison["trials"]) b.controllers.push_back(t.value("controller", ""));
  }
  // Per-trial figures, then the divergence curves of all trials together,
  // then the study-level ones.
  for (const ResultDir& r : results)
    if (r.Has(ResultKind::kAnalysis)) b.Analysis(r);
  b.Divergence(results);
  for (const ResultDir& r : results) {
    if (r.Has(ResultKind::kComparison)) b.Comparison(r);
    if (r.Has(ResultKind::kLut)) b.Lut(r);
    if (r.Has(ResultKind::kTuning)) b.Tuning(r);
  }
  return b.content;
}

ReportContent WriteReport(const std::vector<ResultDir>& results, const std::filesystem::path& out,
                          const ReportOptions& options) {
  ReportContent c = BuildReport(results, options);
  datasets::AtomicDirectory dir(out);
  const std::filesystem::path fig_dir = dir.staging() / "figures";
  std::filesystem::create_directories(fig_dir);
  try {
    RenderFigures(c.figures, fig_dir, options.gnuplot);
  } catch (const std::runtime_error& batch_error) {
    // One figure gnuplot cannot draw must not cost the whole report (an
    // overnight job's report stage): draw each alone, drop the ones that
    // fail with a note quoting gnuplot. If none can be drawn (gnuplot
    // missing), the batch error stands.
    std::vector<Figure> drawn;
    std::string script;
    for (const Figure& f : c.figures) {
      try {
        RenderFigures({f}, fig_dir, options.gnuplot);
        drawn.push_back(f);
        script += GnuplotScript(f, Terminal::kSvg, f.name + ".svg") + GnuplotScript(f, Terminal::kPng, f.name + ".png");
      } catch (const std::runtime_error& e) {
        c.notes.push_back("Figure " + f.name + " not drawn: " + e.what());
        // gnuplot may have left half a file: nothing partial stays.
        for (const char* ext : {".svg", ".png"}) std::filesystem::remove(fig_dir / (f.name + ext));
      }
    }
    if (drawn.empty()) throw;
    datasets::WriteFileAtomic(fig_dir / "figures.gp", script);
    c.figures = drawn;
  }
  // Data and scripts stay with the figures so a figure can be re-styled by hand.
  std::string md = "# " + options.title + "\n\n";
  std::string body;
  body += "<h1>" + Html(options.title) + "</h1>\n<p>Results: ";
  for (size_t i = 0; i < results.size(); ++i) {
    body += (i ? ", " : "") + Html(results[i].path.string()) + " (";
    md += "- " + results[i].path.string() + ":";
    for (size_t k = 0; k < results[i].kinds.size(); ++k) {
      body += (k ? ", " : "") + std::string(ResultKindName(results[i].kinds[k]));
      md += std::string(" ") + ResultKindName(results[i].kinds[k]);
    }
    body += ")";
    md += "\n";
  }
  body += "</p>\n";
  md += "\n";
  if (!c.tables_html.empty()) body += "<h2>Tables</h2>\n" + c.tables_html;
  md += c.markdown;
  body += "<h2>Figures</h2>\n";
  for (const Figure& f : c.figures) {
    // One inline form per figure: decoding a base64 PNG next to every SVG
    // cost the browser more than the rest of the page; a dense plot (every
    // gait cycle of a phase portrait) is lighter as a PNG than as a large
    // SVG DOM. Both files stay in figures/ and are linked.
    const std::string svg = InlineSvg(datasets::ReadFile(fig_dir / (f.name + ".svg")));
    std::string inline_form;
    if (svg.size() <= kMaxInlineSvgBytes) {
      inline_form = "<div class=\"svg\">" + svg + "</div>";
    } else {
      inline_form = "<img alt=\"" + Html(f.name) + "\" width=\"" + std::to_string(f.width_px) + "\" height=\"" +
                    std::to_string(f.height_px) + "\" src=\"data:image/png;base64," +
                    Base64(datasets::ReadFile(fig_dir / (f.name + ".png"))) + "\">";
    }
    body += "<figure id=\"" + f.name + "\">" + inline_form + "<figcaption>" + Html(f.caption) +
            " <span class=\"files\">(<a href=\"figures/" + f.name + ".svg\">SVG</a>, <a href=\"figures/" + f.name +
            ".png\">PNG</a>)</span></figcaption></figure>\n";
    md += "![" + f.caption + "](figures/" + f.name + ".svg)\n\n";
  }
  if (!c.notes.empty()) {
    body += "<h2>Notes</h2><ul class=\"notes\">";
    md += "## Notes\n\n";
    for (const auto& n : c.notes) {
      body += "<li>" + Html(n) + "</li>";
      md += "- " + n + "\n";
    }
    body += "</ul>\n";
  }
  const std::string html =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + Html(options.title) +
      "</title><style>body{font-family:sans-serif;max-width:1000px;margin:auto;padding:1em}"
      "table.paper{border-collapse:collapse;margin:1em 0}table.paper td,table.paper th{border-top:1px solid #888;"
      "border-bottom:1px solid #888;padding:2px 8px;text-align:right}caption{font-weight:bold;text-align:left}"
      "figure{margin:1.5em 0;page-break-inside:avoid}figcaption{font-size:90%}img{max-width:100%}"
      ".files{font-size:85%;color:#555}@media print{.files{display:none}}</style></head><body>\n" + body +
      // Records each image's decoded width so a headless browser's DOM dump
      // shows whether every image loaded (0 = broken), and the page's own
      // load time (navigation start to load event, browser start-up excluded).
      "<script>window.addEventListener('load',function(){document.body.setAttribute('data-load-ms',performance.now().toFixed(0));"
      "var ims=document.images,ok=0;"
      "for(var i=0;i<ims.length;i++){ims[i].setAttribute('data-natural-width',ims[i].naturalWidth);if(ims[i].naturalWidth>0)ok++;}"
      "var s=document.querySelectorAll('figure svg'),p=0;for(var j=0;j<s.length;j++){if(s[j].querySelectorAll('path').length>0)p++;}"
      "document.body.setAttribute('data-images-ok',ok+'/'+ims.length);document.body.setAttribute('data-svgs-with-paths',p+'/'+s.length);"
      "document.body.setAttribute('data-figures',document.querySelectorAll('figure').length);"
      "});</script>\n</body></html>\n";
  datasets::WriteFileAtomic(dir.staging() / "report.html", html);
  datasets::WriteFileAtomic(dir.staging() / "report.md", md);
  dir.Commit();
  return c;
}

}  // namespace ankletune::reports
