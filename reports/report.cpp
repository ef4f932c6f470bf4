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
        if (!IsNum(q[i]) || !IsNum(m[i])) continue;
        const double p = pct[i].get<double>();
        const std::string row = Fmt(q[i].get<double>()) + " " + Fmt(m[i].get<double>()) + "\n";
        if (p <= stance_end) st += row;
        if (p >= stance_end) sw += row;
      }
      for (double f : {0.0, 0.2, 0.85}) {
        const double target = f * stance_end;
        size_t best = 0;
        for (size_t i = 0; i < pct.size(); ++i)
          if (std::fabs(pct[i].get<double>() - target) < std::fabs(pct[best].get<double>() - target)) best = i;
        if (best < q.size() && IsNum(q[best]) && IsNum(m[best]))
          mk += Fmt(q[best].get<double>()) + " " + Fmt(m[best].get<double>()) + "\n";
      }
      if (!st.empty()) {
        Figure f;
        f.name = Name("moment_angle");
        f.caption = "Ankle moment against angle, " + ctl + " (" + src + "): solid stance, dashed swing, markers at foot strike, 20 % and 85 % of stance.";
        f.data[f.name + "_stance.dat"] = st;
        f.data[f.name + "_swing.dat"] = sw;
        f.data[f.name + "_markers.dat"] = mk;
        f.commands = "set xlabel 'ankle angle [deg]'\nset ylabel 'ankle moment [N·m]'\nset key top left\n"
                     "plot '" + f.name + "_stance.dat' w l lw 2 dt 1 lc rgb '" + col + "' title '" + ctl + " stance', "
                     "'" + f.name + "_swing.dat' w l lw 2 dt 2 lc rgb '" + col + "' title 'swing', "
                     "'" + f.name + "_markers.dat' w p pt 7 ps 1.2 lc rgb '" + col + "' title 'FS, 20 %, 85 %'\n";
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
                           "'' u 1:2 w l lw 2 lc rgb '" + col + "' title '" + ctl + "'";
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
      const json& mq = a["phase_portrait"]["mean"]["angle_deg"];
      const json& mv = a["phase_portrait"]["mean"]["velocity_deg_per_s"];
      for (size_t i = 0; i < mq.size() && i < mv.size(); ++i)
        if (IsNum(mq[i]) && IsNum(mv[i])) mean += Fmt(mq[i].get<double>()) + " " + Fmt(mv[i].get<double>()) + "\n";
      Figure f;
      f.name = Name("phase_portrait");
      f.caption = "Ankle phase portrait, " + ctl + " (" + src + "): every kept cycle faint, the mean orbit bold.";
      f.data[f.name + "_cycles.dat"] = cyc;
      f.data[f.name + "_mean.dat"] = mean;
      f.commands = "set xlabel 'ankle angle [deg]'\nset ylabel 'ankle velocity [deg/s]'\n"
                   "plot '" + f.name + "_cycles.dat' w l lw 0.5 lc rgb '#b0b0b0', '" + f.name + "_mean.dat' w l lw 3 lc rgb '" + col + "' title '" + ctl + " mean'\n";
      content.figures.push_back(f);
    } else {
      Skip("Phase portrait (" + src + ")", "analysis.json has no phase_portrait cycles");
    }
    Skip("Divergence curves (" + src + ")",
         "analysis.json carries λ_S and λ_L per direction but no mean divergence curve to draw the fits on");
  }

  void Comparison(const ResultDir& r) {
    const json& c = r.comparison;
    const std::string src = r.path.filename().string();
    // Δλ per direction by subject and controller: grouped bars.
    std::string d;
    int row = 0;
    std::vector<std::string> labels;
    for (const json& t : c["trials"]) {
      if (t.value("is_baseline", false)) continue;
      std::string line = std::to_string(row);
      bool any = false;
      for (const char* dir : {"ml", "ap", "vt"})
        for (const char* k : {"delta_lambda_s", "delta_lambda_l"}) {
          const json* v = Path(t, {"lyapunov", dir, k});
          line += " " + (v && IsNum(*v) ? Fmt(v->get<double>()) : std::string("NaN"));
          any |= v && IsNum(*v);
        }
      if (!any) continue;
      labels.push_back(t.value("subject", "") + " " + t.value("controller", ""));
      d += line + "\n";
      ++row;
    }
    if (!d.empty()) {
      Figure f;
      f.name = Name("delta_lambda");
      f.caption = "Δλ = λ(AC) − λ(TC) per direction, by subject and controller (" + src + "); negative = more stable.";
      f.data[f.name + ".dat"] = d;
      std::string xt = "set xtics (";
      for (size_t i = 0; i < labels.size(); ++i) xt += (i ? ", " : "") + GnuplotQuote(labels[i]) + " " + std::to_string(i);
      xt += ") rotate by -30\n";
      f.commands = "set style data histogram\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
                   "set ylabel 'Δλ [1/stride]'\nset key outside right\nset xzeroaxis\n" + xt +
                   "plot '" + f.name + ".dat' u 2 t 'ML λ_S' lc rgb '#0072b2', '' u 3 t 'ML λ_L' lc rgb '#56b4e9', "
                   "'' u 4 t 'AP λ_S' lc rgb '#d55e00', '' u 5 t 'AP λ_L' lc rgb '#e69f00', "
                   "'' u 6 t 'VT λ_S' lc rgb '#009e73', '' u 7 t 'VT λ_L' lc rgb '#8fd9b6'\n";
      content.figures.push_back(f);
    } else {
      Skip("Δλ bars (" + src + ")", "no trial with Δλ");
    }
    // MOS bars per side with significance asterisks (from the averages).
    std::string m, stars;
    std::vector<std::string> groups;
    int g = 0;
    const json& rows = c.contains("averages") ? c["averages"] : c["trials"];
    for (const json& a : rows) {
      std::string line = std::to_string(g);
      bool any = false;
      int col = 0;
      for (const char* side : {"left", "right"})
        for (const char* k : {"ml_mm", "ap_mm"}) {
          const json* v = Path(a, {"mos", side, k, "mean"});
          const bool ok = v && IsNum(*v);
          line += " " + (ok ? Fmt(v->get<double>()) : std::string("NaN"));
          any |= ok;
          const json* p = Path(a, {"mos", side, k, "p"});
          if (ok && p && IsNum(*p) && p->get<double>() < options.alpha) {
            // histogram cluster of 4 bars: offsets -0.3 .. 0.3
            stars += Fmt(g - 0.3 + 0.2 * col) + " " + Fmt(v->get<double>()) + "\n";
          }
          ++col;
        }
      if (!any) continue;
      groups.push_back(a.value("controller", "") + " " + a.value("terrain", ""));
      m += line + "\n";
      ++g;
    }
    if (!m.empty()) {
      Figure f;
      f.name = Name("mos_bars");
      f.caption = "MOS_ML and MOS_AP per side, averaged across subjects (" + src + "); * = p < " + Fmt(options.alpha) + " against TC.";
      f.data[f.name + ".dat"] = m;
      f.data[f.name + "_stars.dat"] = stars.empty() ? "NaN NaN\n" : stars;
      std::string xt = "set xtics (";
      for (size_t i = 0; i < groups.size(); ++i) xt += (i ? ", " : "") + GnuplotQuote(groups[i]) + " " + std::to_string(i);
      xt += ")\n";
      f.commands = "set style data histogram\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
                   "set ylabel 'MOS [mm]'\nset key outside right\nset yrange [0:*]\n" + xt +
                   "plot '" + f.name + ".dat' u 2 t 'ML left' lc rgb '#0072b2', '' u 3 t 'AP left' lc rgb '#56b4e9', "
                   "'' u 4 t 'ML right' lc rgb '#d55e00', '' u 5 t 'AP right' lc rgb '#e69f00', "
                   "'" + f.name + "_stars.dat' u 1:($2*1.05):(\"*\") w labels font ',16' notitle\n";
      content.figures.push_back(f);
    } else {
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
    if (xs.empty() || ys.empty() || !mnm || mnm->size() != xs.size() * ys.size()) {
      Skip("LUT1 maps (" + src + ")", "lut.json has no lut1 grid of x.count × y.count values");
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
        if (p.is_object() && IsNum(p.value("smoothness_weight", json())) && IsNum(p.value("cv_rms_nm", json())))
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
    const json* inv = Path(r.fit_report, {"inversion_max_err_nm"});
    if (inv && IsNum(*inv)) {
      content.notes.push_back("LUT inversion error (" + src + "): max " + Fmt(inv->get<double>()) +
                              " N·m (fit_report.json gives the maximum only; no per-node map to plot)");
    } else {
      Skip("LUT inversion error (" + src + ")", "fit_report.json missing or without inversion_max_err_nm");
    }
  }

  void Tuning(const ResultDir& r) {
    const std::string src = r.path.filename().string();
    int run_no = 0;
    for (const json& run : r.tuning["runs"]) {
      ++run_no;
      const json* h = Path(run, {"history"});
      if (!h || !h->is_array() || h->empty()) {
        Skip("Tuning history (" + src + " run " + std::to_string(run_no) + ")", "empty history");
        continue;
      }
      std::vector<std::string> vars;
      if (run.contains("optimum"))
        for (auto it = run["optimum"].begin(); it != run["optimum"].end(); ++it) vars.push_back(it.key());
      std::string d, pts;
      double best = std::numeric_limits<double>::infinity();
      for (const json& e : *h) {
        if (!e.is_object() || !IsNum(e.value("cost", json())) || !IsNum(e.value("index", json()))) continue;
        const double cst = e["cost"].get<double>();
        best = std::min(best, cst);
        d += Fmt(e["index"].get<double>()) + " " + Fmt(cst) + " " + Fmt(best) + "\n";
        if (vars.size() >= 2 && IsNum(e.value(vars[0], json())) && IsNum(e.value(vars[1], json())))
          pts += Fmt(e[vars[0]].get<double>()) + " " + Fmt(e[vars[1]].get<double>()) + " " + Fmt(cst) + "\n";
      }
      Figure f;
      f.name = Name("tuning_history");
      f.caption = "Tuning history (" + src + " run " + std::to_string(run_no) + "): cost per evaluation and best so far.";
      f.data[f.name + ".dat"] = d;
      f.commands = "set xlabel 'evaluation'\nset ylabel 'cost J'\nset logscale y\nset key top right\n"
                   "plot '" + f.name + ".dat' u 1:2 w p pt 7 lc rgb '#0072b2' t 'evaluation', '' u 1:3 w steps lw 2 lc rgb '#d55e00' t 'best so far'\n";
      content.figures.push_back(f);
      if (!pts.empty()) {
        Figure g;
        g.name = Name("cost_landscape");
        g.caption = "Cost landscape around the optimum (" + src + "): evaluated points coloured by cost; cross = optimum.";
        g.data[g.name + ".dat"] = pts;
        g.data[g.name + "_opt.dat"] = Fmt(run["optimum"][vars[0]].get<double>()) + " " + Fmt(run["optimum"][vars[1]].get<double>()) + "\n";
        g.commands = "set xlabel " + GnuplotQuote(vars[0]) + "\nset ylabel " + GnuplotQuote(vars[1]) + "\nset cblabel 'cost J'\nset logscale cb\n"
                     "set palette defined (0 '#08306b', 1 '#6baed6', 2 '#fee391')\n"
                     "plot '" + g.name + ".dat' u 1:2:3 w p pt 7 ps 1.4 lc palette, '" + g.name + "_opt.dat' w p pt 2 ps 3 lw 3 lc rgb '#d55e00' t 'optimum'\n";
        content.figures.push_back(g);
      } else {
        Skip("Cost landscape (" + src + ")", "fewer than two tuned variables in the history");
      }
      if (run.contains("cost") && run["cost"].is_object()) {
        Table t{"Tuning cost (" + src + " run " + std::to_string(run_no) + ")", {"setting", "cost J"}, {}};
        for (auto it = run["cost"].begin(); it != run["cost"].end(); ++it)
          if (IsNum(it.value())) t.rows.push_back({it.key(), MarkedCell(it.value().get<double>(), false, std::numeric_limits<double>::quiet_NaN(), options.alpha, 4)});
        Table o{"Optimum (" + src + " run " + std::to_string(run_no) + ")", {"variable", "value"}, {}};
        for (const auto& v : vars)
          if (IsNum(run["optimum"][v])) o.rows.push_back({v, MarkedCell(run["optimum"][v].get<double>(), false, std::numeric_limits<double>::quiet_NaN(), options.alpha, 3)});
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
  for (const ResultDir& r : results) {
    if (r.Has(ResultKind::kAnalysis)) b.Analysis(r);
    if (r.Has(ResultKind::kComparison)) b.Comparison(r);
    if (r.Has(ResultKind::kLut)) b.Lut(r);
    if (r.Has(ResultKind::kTuning)) b.Tuning(r);
  }
  return b.content;
}

void WriteReport(const std::vector<ResultDir>& results, const std::filesystem::path& out,
                 const ReportOptions& options) {
  ReportContent c = BuildReport(results, options);
  datasets::AtomicDirectory dir(out);
  const std::filesystem::path fig_dir = dir.staging() / "figures";
  std::filesystem::create_directories(fig_dir);
  RenderFigures(c.figures, fig_dir, options.gnuplot);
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
    const std::string svg = InlineSvg(datasets::ReadFile(fig_dir / (f.name + ".svg")));
    const std::string png = datasets::ReadFile(fig_dir / (f.name + ".png"));
    body += "<figure id=\"" + f.name + "\"><div class=\"svg\">" + svg + "</div>"
            "<details><summary>PNG</summary><img alt=\"" + Html(f.name) + "\" src=\"data:image/png;base64," + Base64(png) + "\"></details>"
            "<figcaption>" + Html(f.caption) + "</figcaption></figure>\n";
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
      "@media print{details{display:none}}</style></head><body>\n" + body +
      // Records each image's decoded width so a headless browser's DOM dump
      // shows whether every image loaded (0 = broken).
      "<script>window.addEventListener('load',function(){var ims=document.images,ok=0;"
      "for(var i=0;i<ims.length;i++){ims[i].setAttribute('data-natural-width',ims[i].naturalWidth);if(ims[i].naturalWidth>0)ok++;}"
      "var s=document.querySelectorAll('figure svg'),p=0;for(var j=0;j<s.length;j++){if(s[j].querySelectorAll('path').length>0)p++;}"
      "document.body.setAttribute('data-images-ok',ok+'/'+ims.length);document.body.setAttribute('data-svgs-with-paths',p+'/'+s.length);"
      "});</script>\n</body></html>\n";
  datasets::WriteFileAtomic(dir.staging() / "report.html", html);
  datasets::WriteFileAtomic(dir.staging() / "report.md", md);
  dir.Commit();
}

}  // namespace ankletune::reports
