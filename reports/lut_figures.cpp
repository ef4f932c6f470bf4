#include "reports/lut_figures.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "reports/json_access.h"
#include "reports/paper_style.h"

namespace ankletune::reports {

using json_access::Fmt;
using json_access::IsNum;
using json_access::Numbers;
using json_access::Path;
using nlohmann::json;

std::vector<Figure> LutFigures(const ResultDir& r, const std::function<std::string(const std::string&)>& Name,
                               std::vector<std::string>* notes) {
  std::vector<Figure> figures;
  auto Skip = [&](const std::string& what, const std::string& why) { notes->push_back(what + " skipped: " + why); };
  const std::string src = r.Label();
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
    return figures;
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
    figures.push_back(f);
  };
  {
    Figure f;
    f.name = Name("lut1_surface");
    f.caption = "LUT1: ankle moment over motor position and ankle angle (" + src + ").";
    f.data[f.name + ".dat"] = grid("moment_nm");
    f.commands = xl + "set zlabel 'moment [N·m]' rotate\nset view 60,30\nset hidden3d\nsplot '" + f.name + ".dat' u 1:2:3 w l lc rgb '#0072b2'\n";
    figures.push_back(f);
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
      figures.push_back(f);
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
    figures.push_back(f);
  } else if (inv && IsNum(*inv)) {
    notes->push_back("LUT inversion error (" + src + "): max " + Fmt(inv->get<double>()) +
                            " N·m (fit_report.json has no inversion_error grid to plot)");
  } else {
    Skip("LUT inversion error (" + src + ")", "fit_report.json missing or without inversion_error / inversion_max_err_nm");
  }
  return figures;
}

}  // namespace ankletune::reports
