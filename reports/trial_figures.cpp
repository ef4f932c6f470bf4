#include "reports/trial_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "reports/json_access.h"
#include "reports/paper_style.h"

namespace ankletune::reports {

using json_access::Fmt;
using json_access::kNaN;
using json_access::Number;
using json_access::Numbers;
using json_access::Path;
using json_access::Text;
using nlohmann::json;

namespace {

constexpr const char* kDirs[3] = {"ml", "ap", "vt"};
constexpr const char* kDirNames[3] = {"ML", "AP", "VT"};

Fit ReadFit(const json* f) {
  Fit r;
  if (!f) return r;
  r.from = Number(*f, {"from_strides"});
  r.to = Number(*f, {"to_strides"});
  r.slope = Number(*f, {"slope"});
  r.intercept = Number(*f, {"intercept"});
  r.ok = std::isfinite(r.from) && std::isfinite(r.to) && std::isfinite(r.slope) && std::isfinite(r.intercept) && r.to > r.from;
  return r;
}

std::string Slope(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.3f", std::fabs(v) < 5e-4 ? 0.0 : v);  // no "-0.000"
  return b;
}

// Trials grouped by terrain, in first-seen order.
std::vector<std::string> Terrains(const std::vector<TrialData>& trials) {
  std::vector<std::string> t;
  for (const auto& x : trials)
    if (std::find(t.begin(), t.end(), x.terrain) == t.end()) t.push_back(x.terrain);
  return t;
}

std::vector<const TrialData*> OnTerrain(const std::vector<TrialData>& trials, const std::string& terrain) {
  std::vector<const TrialData*> v;
  for (const auto& x : trials)
    if (x.terrain == terrain) v.push_back(&x);
  std::stable_sort(v.begin(), v.end(), [](const TrialData* a, const TrialData* b) { return KeyBefore(a->key, b->key); });
  return v;
}

// Label of a trial in a key: its controller, and its subject and directory
// when that alone would repeat.
std::string TrialLabel(const TrialData& t, const std::vector<const TrialData*>& peers) {
  int same = 0, same_subject = 0;
  for (const TrialData* p : peers) {
    same += p->key == t.key;
    same_subject += p->key == t.key && p->subject == t.subject;
  }
  std::string l = t.key;
  if (same > 1) l += " " + t.subject;
  if (same_subject > 1) l += " (" + t.src + ")";
  return l;
}

}  // namespace

TrialData ReadTrial(const ResultDir& r) {
  const json& a = r.analysis;
  TrialData t;
  t.src = r.Label();
  t.subject = Text(a, {"session", "subject"}, "?");
  t.terrain = Text(a, {"session", "terrain_label"});
  if (t.terrain.empty()) {
    // analysis.json from before terrain_label: rigid is a null stiffness.
    const double k = Number(a, {"session", "terrain_k_left_kn_per_m"});
    t.terrain = std::isfinite(k) ? Fmt(k) + " kN/m" : "rigid";
  }
  t.controller = Text(a, {"session", "controller_label"});
  if (t.controller.empty()) {
    const std::string c = Text(a, {"session", "controller"}, "?");
    const double k = Number(a, {"session", "k_d_nm_per_deg"});
    t.controller = c == "tibia" || c == "TC" ? "TC" : std::isfinite(k) ? "AC " + Fmt(k) + " Nm/deg" : c;
  }
  t.key = ControllerKey(t.controller, t.terrain);
  t.stride_rule = Text(a, {"strides", "rule", "text"});
  const std::string side = Text(a, {"session", "prosthetic_side"}, "left");
  t.strides_detected = Number(a, {"strides", "summary", side.c_str(), "detected"});
  t.strides_dropped = Number(a, {"strides", "summary", side.c_str(), "dropped_first"});
  t.strides_kept = Number(a, {"strides", "summary", side.c_str(), "kept"});
  t.pct = Numbers(Path(a, {"mean_curves", "cycle_pct"}));
  t.angle_deg = Numbers(Path(a, {"mean_curves", "ankle_angle_deg", "mean"}));
  t.moment_nm = Numbers(Path(a, {"mean_curves", "ankle_moment_nm", "mean"}));
  const double se = Number(a, {"mean_curves", "stance_end_pct"});
  if (std::isfinite(se)) t.stance_end_pct = se;
  if (const json* qs = Path(a, {"quasi_stiffness", "curve"}); qs && qs->is_array())
    for (const json& p : *qs) {
      const double pct = Number(p, {"stance_pct"}), v = Number(p, {"value"});
      if (!std::isfinite(pct) || !std::isfinite(v)) continue;
      const double lo = Number(p, {"ci_low"}), hi = Number(p, {"ci_high"});
      t.qs_pct.push_back(pct);
      t.qs.push_back(v);
      t.qs_lo.push_back(std::isfinite(lo) ? lo : v);
      t.qs_hi.push_back(std::isfinite(hi) ? hi : v);
    }
  t.k_d = Number(a, {"session", "k_d_nm_per_deg"});
  if (const json* pp = Path(a, {"phase_portrait", "cycles"}); pp && pp->is_array())
    for (const json& c : *pp) {
      const std::vector<double> q = Numbers(Path(c, {"angle_deg"})), v = Numbers(Path(c, {"velocity_deg_per_s"}));
      for (size_t i = 0; i < q.size() && i < v.size(); ++i) {
        t.pp_angle.push_back(q[i]);
        t.pp_velocity.push_back(v[i]);
      }
      t.pp_angle.push_back(kNaN);
      t.pp_velocity.push_back(kNaN);
    }
  t.pp_mean_angle = Numbers(Path(a, {"phase_portrait", "mean", "angle_deg"}));
  t.pp_mean_velocity = Numbers(Path(a, {"phase_portrait", "mean", "velocity_deg_per_s"}));
  for (int d = 0; d < 3; ++d) {
    TrialData::Direction& x = t.dir[d];
    const json* l = Path(a, {"lyapunov", kDirs[d]});
    if (!l) continue;
    const json* dv = Path(*l, {"divergence"});
    x.t = Numbers(dv ? Path(*dv, {"time_strides"}) : nullptr);
    x.mean = Numbers(dv ? Path(*dv, {"mean_ln_distance"}) : nullptr);
    x.sd = Numbers(dv ? Path(*dv, {"sd_ln_distance"}) : nullptr);
    x.short_fit = ReadFit(dv ? Path(*dv, {"short_fit"}) : nullptr);
    x.long_fit = ReadFit(dv ? Path(*dv, {"long_fit"}) : nullptr);
    x.lambda_s = Number(*l, {"lambda_s", "mean"});
    x.lambda_l = Number(*l, {"lambda_l", "mean"});
    x.delay = Number(*l, {"delay", "mean"});
    x.dim = Number(*l, {"dim", "mean"});
    x.sens_dims = Numbers(Path(*l, {"dimension_sensitivity", "dims"}));
    x.sens_s = Numbers(Path(*l, {"dimension_sensitivity", "lambda_s"}));
    x.sens_l = Numbers(Path(*l, {"dimension_sensitivity", "lambda_l"}));
  }
  return t;
}

std::vector<Plot> MomentAnglePlots(const std::vector<TrialData>& trials, const std::vector<std::string>& all_keys,
                                   const std::function<std::string(const std::string&)>& name,
                                   std::vector<std::string>* notes) {
  std::vector<Plot> out;
  for (const std::string& terrain : Terrains(trials)) {
    std::vector<const TrialData*> with;
    for (const TrialData* t : OnTerrain(trials, terrain)) {
      bool any = false;
      for (size_t i = 0; i < t->pct.size() && i < t->angle_deg.size() && i < t->moment_nm.size(); ++i)
        any |= std::isfinite(t->pct[i]) && std::isfinite(t->angle_deg[i]) && std::isfinite(t->moment_nm[i]);
      if (any) with.push_back(t);
      else notes->push_back("Moment-angle curve (" + t->src + ") skipped: analysis.json has no finite mean_curves");
    }
    if (with.empty()) continue;
    std::vector<std::string> subjects;
    for (const TrialData* t : with)
      if (std::find(subjects.begin(), subjects.end(), t->subject) == subjects.end()) subjects.push_back(t->subject);
    Plot p;
    p.name = name("moment_angle");
    p.cols = static_cast<int>(subjects.size());
    p.width_px = std::max(720, 480 * p.cols);
    p.caption = "Ankle moment against angle, " + terrain + ": every trial's mean curve, stance solid, swing dashed; "
                "circle = foot strike, triangle = 20 % of stance, square = 85 % of stance (the quasi-stiffness window).";
    for (const std::string& subject : subjects) {
      Panel panel;
      panel.title = terrain + (subjects.size() > 1 ? ", " + subject : "");
      panel.xlabel = "ankle angle [deg]";
      panel.ylabel = "ankle moment [N·m]";
      panel.key = "top left";
      std::vector<const TrialData*> peers;
      for (const TrialData* t : with)
        if (t->subject == subject) peers.push_back(t);
      for (const TrialData* t : peers) {
        const std::string colour = PaperColour(t->key, all_keys);
        Series stance, swing;
        stance.label = TrialLabel(*t, peers);
        stance.colour = swing.colour = colour;
        swing.dash = 2;
        for (size_t i = 0; i < t->pct.size() && i < t->angle_deg.size() && i < t->moment_nm.size(); ++i) {
          if (t->pct[i] <= t->stance_end_pct) {
            stance.x.push_back(t->angle_deg[i]);
            stance.y.push_back(t->moment_nm[i]);
          }
          if (t->pct[i] >= t->stance_end_pct) {
            swing.x.push_back(t->angle_deg[i]);
            swing.y.push_back(t->moment_nm[i]);
          }
        }
        panel.series.push_back(stance);
        panel.series.push_back(swing);
        const double fractions[3] = {0.0, 0.2, 0.85};
        const int types[3] = {7, 9, 5};
        for (int m = 0; m < 3; ++m) {
          const double target = fractions[m] * t->stance_end_pct;
          size_t best = t->pct.size();
          for (size_t i = 0; i < t->pct.size(); ++i)
            if (std::isfinite(t->pct[i]) && (best == t->pct.size() || std::fabs(t->pct[i] - target) < std::fabs(t->pct[best] - target)))
              best = i;
          Series mk;
          mk.style = SeriesStyle::kPoints;
          mk.colour = colour;
          mk.point_type = types[m];
          mk.point_size = 1.4;
          if (best < t->angle_deg.size() && best < t->moment_nm.size()) {
            mk.x.push_back(t->angle_deg[best]);
            mk.y.push_back(t->moment_nm[best]);
          }
          panel.series.push_back(mk);
        }
      }
      // The three symbols once in the key, in black.
      const char* what[3] = {"foot strike", "20 % stance", "85 % stance"};
      const int types[3] = {7, 9, 5};
      for (int m = 0; m < 3; ++m) {
        Series k;
        k.style = SeriesStyle::kPoints;
        k.point_type = types[m];
        k.label = what[m];
        panel.series.push_back(k);
      }
      p.panels.push_back(panel);
    }
    out.push_back(p);
  }
  return out;
}

std::vector<Plot> DivergencePlots(const std::vector<TrialData>& trials, const std::vector<std::string>& all_keys,
                                  const std::function<std::string(const std::string&)>& name,
                                  std::vector<std::string>* notes) {
  std::vector<Plot> out;
  const std::vector<std::string> terrains = Terrains(trials);
  for (int d = 0; d < 3; ++d) {
    Plot p;
    std::vector<Panel> panels;
    for (const std::string& terrain : terrains) {
      Panel panel;
      panel.title = std::string(kDirNames[d]) + ", " + terrain;
      panel.xlabel = "time [strides]";
      panel.ylabel = "<ln d> (" + std::string(kDirNames[d]) + ")";
      panel.key = "bottom right";
      const std::vector<const TrialData*> peers = OnTerrain(trials, terrain);
      std::vector<Series> bands, lines, fits;
      for (const TrialData* t : peers) {
        const TrialData::Direction& x = t->dir[d];
        bool any = false;
        for (size_t i = 0; i < x.t.size() && i < x.mean.size(); ++i) any |= std::isfinite(x.t[i]) && std::isfinite(x.mean[i]);
        if (!any) {
          notes->push_back(std::string("Divergence curve ") + kDirNames[d] + " (" + t->src +
                           ") skipped: analysis.json has no lyapunov." + kDirs[d] + ".divergence curve");
          continue;
        }
        const std::string colour = PaperColour(t->key, all_keys);
        Series band, line;
        band.style = SeriesStyle::kBand;
        band.colour = line.colour = colour;
        line.line_width = 1.5;
        std::string label = TrialLabel(*t, peers);
        if (x.short_fit.ok) label += ": λ_S = " + Slope(x.short_fit.slope);
        if (x.long_fit.ok) label += std::string(x.short_fit.ok ? "," : ":") + " λ_L = " + Slope(x.long_fit.slope);
        if (x.short_fit.ok || x.long_fit.ok) label += " /stride";
        line.label = label;
        for (size_t i = 0; i < x.t.size() && i < x.mean.size(); ++i) {
          line.x.push_back(x.t[i]);
          line.y.push_back(x.mean[i]);
          const double s = i < x.sd.size() && std::isfinite(x.sd[i]) ? x.sd[i] : kNaN;
          band.x.push_back(x.t[i]);
          band.lo.push_back(x.mean[i] - s);
          band.hi.push_back(x.mean[i] + s);
        }
        if (x.sd.size() == x.mean.size()) bands.push_back(band);
        lines.push_back(line);
        for (const auto& [fit, dash] : {std::make_pair(x.short_fit, 2), std::make_pair(x.long_fit, 3)}) {
          if (!fit.ok) continue;
          Series f;
          f.colour = colour;
          f.dash = dash;
          f.line_width = 2.5;
          f.reference = true;
          f.x = {fit.from, fit.to};
          f.y = {fit.slope * fit.from + fit.intercept, fit.slope * fit.to + fit.intercept};
          fits.push_back(f);
        }
      }
      if (lines.empty()) continue;
      panel.series = bands;
      panel.series.insert(panel.series.end(), lines.begin(), lines.end());
      panel.series.insert(panel.series.end(), fits.begin(), fits.end());
      panels.push_back(panel);
    }
    if (panels.empty()) continue;
    p.name = name(std::string("divergence_") + kDirs[d]);
    p.panels = panels;
    p.cols = static_cast<int>(panels.size());
    p.width_px = std::max(720, 520 * p.cols);
    p.height_px = 520;
    p.caption = std::string("Divergence curves, ") + kDirNames[d] +
                ", one panel per terrain: mean ln distance of nearest-neighbour pairs (band ± 1 SD over windows) per trial "
                "in its controller's colour; the λ_S fit dashed and the λ_L fit dotted over their stride ranges, slopes in "
                "the key [1/stride].";
    out.push_back(p);
  }
  return out;
}

std::vector<Plot> TrialPlots(const TrialData& t, const std::vector<std::string>& all_keys,
                             const std::function<std::string(const std::string&)>& name,
                             std::vector<std::string>* notes) {
  std::vector<Plot> out;
  const std::string colour = PaperColour(t.key, all_keys);
  const std::string who = t.key + ", " + t.terrain + ", " + t.subject + " (" + t.src + ")";
  if (!t.qs.empty()) {
    Plot p;
    p.name = name("quasi_stiffness");
    p.caption = "Quasi-stiffness over 20-85 % of stance, " + who + ", with its confidence band; dashed line: K_d.";
    Panel panel;
    panel.xlabel = "stance [%]";
    panel.ylabel = "quasi-stiffness [N·m/deg]";
    panel.key = "top left";
    panel.xmin = 20;
    panel.xmax = 85;
    panel.x_fixed = true;
    Series band, line;
    band.style = SeriesStyle::kBand;
    band.label = "95 % CI";
    band.colour = line.colour = colour;
    band.x = line.x = t.qs_pct;
    band.lo = t.qs_lo;
    band.hi = t.qs_hi;
    line.y = t.qs;
    line.label = t.key;
    panel.series = {band, line};
    if (std::isfinite(t.k_d)) {
      Series kd;
      kd.colour = colour;
      kd.dash = 2;
      kd.line_width = 1.5;
      kd.label = "K_d";
      kd.reference = true;
      kd.x = {20, 85};
      kd.y = {t.k_d, t.k_d};
      panel.series.push_back(kd);
    }
    p.panels = {panel};
    out.push_back(p);
  } else {
    notes->push_back("Quasi-stiffness (" + t.src + ") skipped: analysis.json has no finite quasi_stiffness.curve");
  }
  bool cycles = false, mean = false;
  for (size_t i = 0; i < t.pp_angle.size(); ++i) cycles |= std::isfinite(t.pp_angle[i]) && std::isfinite(t.pp_velocity[i]);
  for (size_t i = 0; i < t.pp_mean_angle.size() && i < t.pp_mean_velocity.size(); ++i)
    mean |= std::isfinite(t.pp_mean_angle[i]) && std::isfinite(t.pp_mean_velocity[i]);
  if (cycles || mean) {
    Plot p;
    p.name = name("phase_portrait");
    p.caption = "Ankle phase portrait, " + who + ": every kept cycle faint, the mean orbit bold.";
    Panel panel;
    panel.xlabel = "ankle angle [deg]";
    panel.ylabel = "ankle velocity [deg/s]";
    Series c, m;
    c.colour = "#b0b0b0";
    c.line_width = 0.5;
    c.x = t.pp_angle;
    c.y = t.pp_velocity;
    m.colour = colour;
    m.line_width = 3;
    m.label = t.key + " mean";
    m.x = t.pp_mean_angle;
    m.y = t.pp_mean_velocity;
    if (cycles) panel.series.push_back(c);
    if (mean) panel.series.push_back(m);
    p.panels = {panel};
    out.push_back(p);
  } else {
    notes->push_back("Phase portrait (" + t.src + ") skipped: no finite samples in phase_portrait");
  }
  return out;
}

Table SensitivityTable(const std::vector<TrialData>& trials) {
  Table t{"Lyapunov exponents against the embedding dimension (λ at d − 1, d, d + 1; τ fixed)",
          {"trial", "direction", "τ", "d", "λ_S at d−1, d, d+1", "λ_L at d−1, d, d+1", "max change λ_S"},
          {}};
  for (const TrialData& x : trials) {
    for (int d = 0; d < 3; ++d) {
      const TrialData::Direction& r = x.dir[d];
      if (r.sens_dims.empty()) continue;
      auto list = [&](const std::vector<double>& v) {
        std::string s;
        for (size_t i = 0; i < v.size(); ++i) {
          char b[32];
          std::snprintf(b, sizeof(b), "%.3f", v[i]);
          s += (i ? ", " : "") + (std::isfinite(v[i]) ? std::string(b) : std::string("–"));
        }
        return s;
      };
      std::string dims;
      for (size_t i = 0; i < r.sens_dims.size(); ++i) dims += (i ? "/" : "") + Fmt(r.sens_dims[i]);
      double worst = 0.0;
      for (double v : r.sens_s)
        if (std::isfinite(v) && std::isfinite(r.lambda_s) && r.lambda_s != 0.0)
          worst = std::max(worst, std::fabs(v - r.lambda_s) / std::fabs(r.lambda_s));
      char w[32];
      std::snprintf(w, sizeof(w), "%.1f %%", 100.0 * worst);
      t.rows.push_back({x.key + " " + x.subject + " (" + x.src + ")", kDirNames[d], Fmt(r.delay), Fmt(r.dim) + " (of " + dims + ")",
                        list(r.sens_s), list(r.sens_l), w});
    }
  }
  return t;
}

}  // namespace ankletune::reports
