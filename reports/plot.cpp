#include "reports/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <nlohmann/json.hpp>

namespace ankletune::reports {

using nlohmann::json;

namespace {

std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

const char* StyleName(SeriesStyle s) {
  switch (s) {
    case SeriesStyle::kLine: return "line";
    case SeriesStyle::kPoints: return "points";
    case SeriesStyle::kErrorPoints: return "error_points";
    case SeriesStyle::kBars: return "bars";
    case SeriesStyle::kBand: return "band";
    case SeriesStyle::kSteps: return "steps";
    case SeriesStyle::kPalettePoints: return "palette_points";
    case SeriesStyle::kStars: return "stars";
  }
  return "?";
}

double At(const std::vector<double>& v, size_t i) {
  return i < v.size() ? v[i] : std::numeric_limits<double>::quiet_NaN();
}

// Values a series puts on the y axis (with its error bars and band).
void YExtent(const Series& s, double* lo, double* hi, bool positive_only) {
  auto take = [&](double v) {
    if (!std::isfinite(v) || (positive_only && !(v > 0.0))) return;
    *lo = std::min(*lo, v);
    *hi = std::max(*hi, v);
  };
  for (size_t i = 0; i < s.y.size(); ++i) {
    const double y = s.y[i], e = At(s.err, i);
    take(y);
    if (std::isfinite(y) && std::isfinite(e)) {
      take(y - e);
      take(y + e);
    }
  }
  for (double v : s.lo) take(v);
  for (double v : s.hi) take(v);
}

json Finite(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(std::isfinite(x) ? json(x) : json(nullptr));
  return a;
}

bool AnyFinite(const Series& s) {
  for (size_t i = 0; i < s.y.size() && i < s.x.size(); ++i)
    if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) return true;
  if (s.style == SeriesStyle::kBand)
    for (size_t i = 0; i < s.x.size(); ++i)
      if (std::isfinite(At(s.lo, i)) && std::isfinite(At(s.hi, i))) return true;
  return false;
}

}  // namespace

std::vector<double> LogTicks(double lo, double hi) {
  std::vector<double> t;
  if (!(lo > 0.0) || !(hi > lo)) return {lo, hi};
  for (int e = static_cast<int>(std::floor(std::log10(lo))) - 1; e <= static_cast<int>(std::ceil(std::log10(hi))); ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (v >= lo * (1 - 1e-12) && v <= hi * (1 + 1e-12)) t.push_back(v);
    }
  if (t.size() < 2) {
    // A narrow log range (2.7-3.2): ticks at round steps of the span.
    t.clear();
    const double step = std::pow(10.0, std::floor(std::log10((hi - lo) / 2.0)));
    for (double v = std::ceil(lo / step) * step; v <= hi; v += step) t.push_back(v);
    if (t.size() < 2) t = {lo, hi};
  }
  return t;
}

void FitRanges(Plot* plot) {
  for (Panel& p : plot->panels) {
    if (p.log_y) {
      for (const Series& s : p.series) {
        for (double v : s.y)
          if (std::isfinite(v) && !(v > 0.0)) p.log_y = false;
        if (s.style == SeriesStyle::kBars) p.log_y = false;
      }
    }
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Series& s : p.series) YExtent(s, &lo, &hi, p.log_y);
    if (p.y_include_zero && !p.log_y) {
      lo = std::min(lo, 0.0);
      hi = std::max(hi, 0.0);
    }
    if (!std::isfinite(lo)) {
      lo = 0.0;
      hi = 1.0;
    }
    if (p.log_y) {
      if (hi <= lo) {
        lo /= 1.2;
        hi *= 1.2;
      }
      const double f = std::pow(hi / lo, 0.08);
      p.ymin = lo / f;
      p.ymax = hi * f;
    } else {
      const double span = hi > lo ? hi - lo : std::max(std::fabs(hi), 1e-3);
      p.ymin = lo - 0.08 * span;
      p.ymax = hi + 0.08 * span;
      // Bars start at zero: do not pad below a zero base.
      if (lo == 0.0 && p.y_include_zero) p.ymin = std::min(0.0, p.ymin);
    }
    if (p.x_fixed) continue;
    double xl = std::numeric_limits<double>::infinity(), xh = -xl;
    bool only_lines = true;
    for (const Series& s : p.series) {
      const double half = s.style == SeriesStyle::kBars ? s.bar_width / 2 : 0.0;
      only_lines &= s.style == SeriesStyle::kLine || s.style == SeriesStyle::kBand || s.style == SeriesStyle::kSteps;
      for (double x : s.x)
        if (std::isfinite(x)) {
          xl = std::min(xl, x - half);
          xh = std::max(xh, x + half);
        }
    }
    for (double v : p.vertical_lines) {
      xl = std::min(xl, v);
      xh = std::max(xh, v);
    }
    for (const auto& t : p.xtics) {
      xl = std::min(xl, t.second - 0.5);
      xh = std::max(xh, t.second + 0.5);
    }
    if (!std::isfinite(xl)) {
      xl = 0.0;
      xh = 1.0;
    }
    if (xh <= xl) {
      const double pad = std::max(std::fabs(xl) * 0.05, 0.5);
      xl -= pad;
      xh += pad;
    } else if (!only_lines && p.xtics.empty()) {
      const double pad = 0.05 * (xh - xl);
      xl -= pad;
      xh += pad;
    }
    p.xmin = xl;
    p.xmax = xh;
  }
}

json PlotManifest(const Plot& plot) {
  json m{{"name", plot.name}, {"caption", plot.caption}, {"rows", plot.rows}, {"cols", plot.cols},
         {"title", plot.title}, {"panels", json::array()}};
  for (const Panel& p : plot.panels) {
    json j{{"title", p.title}, {"xlabel", p.xlabel}, {"ylabel", p.ylabel}, {"log_y", p.log_y},
           {"x_range", {p.xmin, p.xmax}}, {"y_range", {p.ymin, p.ymax}}, {"xtic_labels", json::array()},
           {"legend", json::array()}, {"key", p.key}, {"series", json::array()}};
    if (!p.cblabel.empty()) j["colour_bar"] = {{"label", p.cblabel}, {"range", {p.cbmin, p.cbmax}}};
    for (const auto& t : p.xtics) j["xtic_labels"].push_back(t.first);
    for (const Series& s : p.series) {
      if (!AnyFinite(s) && s.label.empty()) continue;
      if (!s.label.empty() && !p.key.empty()) j["legend"].push_back(s.label);
      json sj{{"label", s.label}, {"style", StyleName(s.style)}, {"colour", s.colour}, {"point_type", s.point_type},
              {"x", Finite(s.x)}, {"y", Finite(s.y)}};
      if (s.reference) sj["reference"] = true;
      if (!s.err.empty()) sj["err"] = Finite(s.err);
      if (!s.lo.empty()) sj["lo"] = Finite(s.lo);
      if (!s.hi.empty()) sj["hi"] = Finite(s.hi);
      j["series"].push_back(sj);
    }
    if (!p.vertical_label.empty() && !p.vertical_lines.empty() && !p.key.empty()) j["legend"].push_back(p.vertical_label);
    m["panels"].push_back(j);
  }
  return m;
}

Figure Render(Plot plot) {
  FitRanges(&plot);
  Figure f;
  f.name = plot.name;
  f.caption = plot.caption;
  f.width_px = plot.width_px;
  f.height_px = plot.height_px;
  f.enhanced = false;
  std::string c = "set style fill solid 0.85 border -1\nset boxwidth 1 absolute\n";
  const bool multi = plot.panels.size() > 1;
  bool colour_box = false;
  for (const Panel& p : plot.panels) colour_box |= !p.cblabel.empty() && p.colour_box;
  if (multi) {
    c += "set multiplot layout " + std::to_string(plot.rows) + "," + std::to_string(plot.cols) +
         (plot.title.empty() ? std::string() : " title " + GnuplotQuote(plot.title)) + " margins 0.08," + (colour_box ? "0.88" : "0.97") + ",0.1," + Fmt(plot.top_margin) + " spacing 0.07,0.13\n";
  } else if (!plot.title.empty()) {
    c += "set title " + GnuplotQuote(plot.title) + "\n";
  }
  for (size_t pi = 0; pi < plot.panels.size(); ++pi) {
    const Panel& p = plot.panels[pi];
    // Panels share one gnuplot state: undo what the previous one set.
    c += "unset logscale\nunset arrow\nunset label\nunset colorbox\nunset xzeroaxis\nset xtics autofreq nomirror\n"
         "set ytics autofreq nomirror\nset format y '% h'\nset format cb '% h'\nset key default\n";
    if (multi) c += "set title " + GnuplotQuote(p.title) + "\n";
    else if (!p.title.empty() && plot.title.empty()) c += "set title " + GnuplotQuote(p.title) + "\n";
    c += "set xlabel " + GnuplotQuote(p.xlabel) + "\nset ylabel " + GnuplotQuote(p.ylabel) + "\n";
    c += "set xrange [" + Fmt(p.xmin) + ":" + Fmt(p.xmax) + "]\nset yrange [" + Fmt(p.ymin) + ":" + Fmt(p.ymax) + "]\n";
    if (!p.xtics.empty()) {
      std::string t;
      for (size_t i = 0; i < p.xtics.size(); ++i) t += (i ? ", " : "") + GnuplotQuote(p.xtics[i].first) + " " + Fmt(p.xtics[i].second);
      c += "set xtics (" + t + ")" + (p.xtics.size() > 4 ? " rotate by -30" : "") + "\n";
    }
    if (p.log_y) {
      c += "set logscale y\n";
      std::string t;
      const std::vector<double> ticks = LogTicks(p.ymin, p.ymax);
      for (size_t i = 0; i < ticks.size(); ++i) t += (i ? ", " : "") + Fmt(ticks[i]);
      c += "set ytics (" + t + ")\n";
    }
    if (p.zero_line) c += "set xzeroaxis lt -1 lw 1\n";
    c += p.key.empty() ? "unset key\n" : "set key " + p.key + " font ',9' samplen 2\n";
    if (!p.cblabel.empty()) {
      c += std::string(p.colour_box ? "set colorbox\n" : "unset colorbox\n") + "set cblabel " + GnuplotQuote(p.cblabel) + "\nset cbrange [" + Fmt(p.cbmin) + ":" +
           Fmt(p.cbmax > p.cbmin ? p.cbmax : p.cbmin + 1e-9) + "]\nset cbtics autofreq\n"
           "set palette defined (0 '#08306b', 1 '#6baed6', 2 '#fee391')\n";
    }
    for (double v : p.vertical_lines)
      c += "set arrow from first " + Fmt(v) + ", graph 0 to first " + Fmt(v) + ", graph 1 nohead dt 2 lw 2 lc rgb '#d55e00'\n";
    std::vector<std::string> elems;
    for (size_t si = 0; si < p.series.size(); ++si) {
      const Series& s = p.series[si];
      const std::string title = s.label.empty() || p.key.empty() ? " notitle" : " title " + GnuplotQuote(s.label);
      const std::string lc = " lc rgb '" + s.colour + "'";
      if (!AnyFinite(s)) {
        // A legend-only entry (a controller absent from this panel keeps
        // its place in the key); never an element over an empty file.
        if (!s.label.empty() && !p.key.empty()) {
          const std::string kind = s.style == SeriesStyle::kBars ? " w boxes fs solid 0.85" :
                                   s.style == SeriesStyle::kLine || s.style == SeriesStyle::kSteps ? " w l lw 2 dt " + std::to_string(s.dash) :
                                   " w p pt " + std::to_string(s.point_type) + " ps " + Fmt(s.point_size);
          elems.push_back("NaN" + kind + lc + title);
        }
        continue;
      }
      const std::string file = f.name + "_p" + std::to_string(pi + 1) + "_s" + std::to_string(si + 1) + ".dat";
      std::string d;
      const bool breaks = s.style == SeriesStyle::kLine || s.style == SeriesStyle::kBand || s.style == SeriesStyle::kSteps;
      for (size_t i = 0; i < s.x.size(); ++i) {
        const double x = s.x[i], y = At(s.y, i);
        if (s.style == SeriesStyle::kBand) {
          const double a = At(s.lo, i), b = At(s.hi, i);
          if (std::isfinite(x) && std::isfinite(a) && std::isfinite(b)) d += Fmt(x) + " " + Fmt(a) + " " + Fmt(b) + "\n";
          continue;
        }
        if (!std::isfinite(x) || !std::isfinite(y)) {
          if (breaks && !d.empty() && d.size() > 1 && d[d.size() - 2] != '\n') d += "\n";
          continue;
        }
        d += Fmt(x) + " " + Fmt(y);
        if (s.style == SeriesStyle::kErrorPoints || s.style == SeriesStyle::kBars) {
          const double e = At(s.err, i);
          d += " " + (std::isfinite(e) ? Fmt(e) : std::string("0"));
        }
        if (s.style == SeriesStyle::kPalettePoints) d += " " + Fmt(At(s.z, i));
        d += "\n";
      }
      f.data[file] = d;
      const std::string src = "'" + file + "'";
      switch (s.style) {
        case SeriesStyle::kLine:
          elems.push_back(src + " u 1:2 w l lw " + Fmt(s.line_width) + " dt " + std::to_string(s.dash) + lc + title);
          break;
        case SeriesStyle::kSteps:
          elems.push_back(src + " u 1:2 w steps lw " + Fmt(s.line_width) + lc + title);
          break;
        case SeriesStyle::kPoints:
          elems.push_back(src + " u 1:2 w p pt " + std::to_string(s.point_type) + " ps " + Fmt(s.point_size) + lc + title);
          break;
        case SeriesStyle::kErrorPoints:
          elems.push_back(src + " u 1:2:3 w yerrorbars pt " + std::to_string(s.point_type) + " ps " + Fmt(s.point_size) +
                          " lw 1.2" + lc + title);
          break;
        case SeriesStyle::kBars: {
          // A light fill: the subjects' markers drawn over a bar stay visible.
          elems.push_back(src + " u 1:2:(" + Fmt(s.bar_width) + ") w boxes fs solid 0.45 border" + lc + lc + title);
          bool has_err = false;
          for (double e : s.err) has_err |= std::isfinite(e) && e > 0.0;
          // As vectors: gnuplot's yerrorbars leave a gap where their (here
          // invisible) point would be, a white notch at the bar's top.
          if (has_err) elems.push_back(src + " u 1:($2-$3):(0):(2*$3) w vectors nohead lw 1.2 lc rgb '#000000' notitle");
          break;
        }
        case SeriesStyle::kBand:
          elems.push_back(src + " u 1:2:3 w filledcurves fs transparent solid 0.18 noborder" + lc + title);
          break;
        case SeriesStyle::kPalettePoints:
          elems.push_back(src + " u 1:2:3 w p pt " + std::to_string(s.point_type) + " ps " + Fmt(s.point_size) + " lc palette" + title);
          break;
        case SeriesStyle::kStars:
          elems.push_back(src + " u 1:2:(\"*\") w labels font ',16' tc rgb '#000000' notitle");
          break;
      }
    }
    if (!p.vertical_label.empty() && !p.vertical_lines.empty() && !p.key.empty())
      elems.push_back("NaN w l dt 2 lw 2 lc rgb '#d55e00' title " + GnuplotQuote(p.vertical_label));
    if (elems.empty()) elems.push_back("NaN notitle");
    std::string plot_line = "plot ";
    for (size_t i = 0; i < elems.size(); ++i) plot_line += (i ? ", \\\n     " : "") + elems[i];
    c += plot_line + "\n";
  }
  if (multi) c += "unset multiplot\n";
  f.commands = c;
  f.data[f.name + ".plot.json"] = PlotManifest(plot).dump(1) + "\n";
  return f;
}

}  // namespace ankletune::reports
