#include "reports/comparison_figures.h"

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include "reports/json_access.h"
#include "reports/paper_style.h"

namespace ankletune::reports {

using json_access::Fmt;
using json_access::Number;
using json_access::Path;
using json_access::Text;
using nlohmann::json;

namespace {

constexpr const char* kDirs[3] = {"ml", "ap", "vt"};
constexpr const char* kDirNames[3] = {"ML", "AP", "VT"};
constexpr const char* kSides[2] = {"left", "right"};
constexpr const char* kMosKinds[2] = {"ml_mm", "ap_mm"};

void AddUnique(std::vector<std::string>* v, const std::string& s) {
  if (std::find(v->begin(), v->end(), s) == v->end()) v->push_back(s);
}

bool LambdaStar(const json& l, const char* w, double alpha) {
  const double p = Number(l, {(std::string("p_") + w).c_str()});
  if (std::isfinite(p)) return p < alpha;
  const json* f = Path(l, {(std::string("significant_") + w).c_str()});
  return f && f->is_boolean() && f->get<bool>();
}

// Keys present on a terrain in any of `values`, in paper order.
std::vector<std::string> KeysOn(const std::string& terrain, std::initializer_list<const std::vector<ControllerValue>*> values) {
  std::vector<std::string> keys;
  for (const auto* v : values)
    for (const ControllerValue& c : *v)
      if (c.terrain == terrain) AddUnique(&keys, c.key);
  std::sort(keys.begin(), keys.end(), KeyBefore);
  return keys;
}

}  // namespace

ComparisonData ReadComparison(const json& c, double alpha) {
  ComparisonData d;
  d.stride_rule = Text(c, {"stride_rule", "text"});
  d.embedding = Text(c, {"embedding", "note"});
  const json* trials = Path(c, {"trials"});
  const json* averages = Path(c, {"averages"});
  if (trials && trials->is_array()) {
    for (const json& t : *trials) {
      const std::string terrain = Text(t, {"terrain"}), subject = Text(t, {"subject"});
      AddUnique(&d.subjects, subject);
      AddUnique(&d.keys, ControllerKey(Text(t, {"controller"}), terrain));
      if (t.value("is_baseline", false)) continue;
      for (int w = 0; w < 2; ++w)
        for (int k = 0; k < 3; ++k) {
          const json* l = Path(t, {"lyapunov", kDirs[k]});
          if (!l) continue;
          const char* ws = w == 0 ? "s" : "l";
          ControllerValue v{terrain, ControllerKey(Text(t, {"controller"}), terrain), subject,
                            Number(*l, {(std::string("delta_lambda_") + ws).c_str()}),
                            Number(*l, {(std::string("lambda_") + ws).c_str(), "sd"}), LambdaStar(*l, ws, alpha)};
          if (!std::isfinite(v.value)) continue;
          AddUnique(&d.terrains, terrain);
          d.delta[w][k].push_back(v);
        }
    }
  }
  if (averages && averages->is_array()) {
    for (const json& a : *averages) {
      const std::string terrain = Text(a, {"terrain"});
      const std::string key = ControllerKey(Text(a, {"controller"}), terrain);
      if (a.value("is_baseline", false)) continue;
      for (int w = 0; w < 2; ++w)
        for (int k = 0; k < 3; ++k) {
          const json* l = Path(a, {"lyapunov", kDirs[k]});
          if (!l) continue;
          const char* ws = w == 0 ? "s" : "l";
          ControllerValue v{terrain, key, "average", Number(*l, {(std::string("delta_lambda_") + ws).c_str()}),
                            Number(*l, {(std::string("lambda_") + ws).c_str(), "sd"}), LambdaStar(*l, ws, alpha)};
          if (std::isfinite(v.value)) d.delta_mean[w][k].push_back(v);
        }
    }
  }
  // Margins: the averages (pooled cycles) when there are any, else the trials.
  const json* rows = averages && averages->is_array() && !averages->empty() ? averages : trials;
  if (rows && rows->is_array()) {
    for (const json& a : *rows) {
      const std::string terrain = Text(a, {"terrain"});
      const std::string key = ControllerKey(Text(a, {"controller"}), terrain);
      AddUnique(&d.keys, key);
      for (int k = 0; k < 2; ++k)
        for (int s = 0; s < 2; ++s) {
          const json* m = Path(a, {"mos", kSides[s], kMosKinds[k]});
          if (!m) continue;
          const double p = Number(*m, {"p"});
          ControllerValue v{terrain, key, Text(a, {"subject"}, "average"), Number(*m, {"mean"}), Number(*m, {"sd"}),
                            std::isfinite(p) && p < alpha};
          if (std::isfinite(v.value)) d.mos[k][s].push_back(v);
        }
    }
  }
  std::sort(d.keys.begin(), d.keys.end(), KeyBefore);
  return d;
}

std::vector<Plot> ComparisonPlots(const ComparisonData& d, const std::string& name_delta, const std::string& name_mos,
                                  const std::string& src, double alpha, const std::vector<std::string>& all_keys) {
  std::vector<Plot> out;
  const std::string a = Fmt(alpha);
  if (!d.terrains.empty()) {
    Plot p;
    p.name = name_delta;
    p.rows = 2;
    p.cols = static_cast<int>(d.terrains.size());
    p.width_px = std::max(720, 420 * p.cols);
    p.height_px = 680;
    p.top_margin = 0.84;
    std::string markers;
    for (size_t s = 0; s < d.subjects.size(); ++s)
      markers += (s ? ", " : "") + std::string(SubjectMarkerName(s)) + " " + d.subjects[s];
    p.caption = "Δλ = λ(controller) − λ(TC on the same terrain) per direction, one panel per terrain (" + src +
                "): bars = average across subjects, markers = subjects (" + markers +
                "), error bars = within-trial SD over windows; negative = more stable; * = p < " + a + " against TC." +
                (d.stride_rule.empty() ? "" : " Strides: " + d.stride_rule + ".");
    for (int w = 0; w < 2; ++w) {
      for (size_t ti = 0; ti < d.terrains.size(); ++ti) {
        const std::string& terrain = d.terrains[ti];
        Panel panel;
        panel.title = std::string(w == 0 ? "Δλ_S" : "Δλ_L") + ", " + terrain;
        panel.ylabel = std::string(w == 0 ? "Δλ_S" : "Δλ_L") + " [1/stride]";
        panel.y_include_zero = true;
        panel.zero_line = true;
        for (int k = 0; k < 3; ++k) panel.xtics.push_back({kDirNames[k], static_cast<double>(k)});
        std::vector<std::string> keys;
        for (int k = 0; k < 3; ++k)
          for (const auto& v : KeysOn(terrain, {&d.delta[w][k], &d.delta_mean[w][k]})) AddUnique(&keys, v);
        std::sort(keys.begin(), keys.end(), KeyBefore);
        const double n = static_cast<double>(std::max<size_t>(keys.size(), 1));
        const double width = 0.8 / n;
        const bool legend_panel = w == 0 && ti == 0;
        panel.key = legend_panel ? kSharedKey : "";
        double span_lo = 0.0, span_hi = 0.0;
        for (int k = 0; k < 3; ++k)
          for (const auto& v : d.delta[w][k]) {
            if (v.terrain != terrain) continue;
            span_lo = std::min(span_lo, v.value - (std::isfinite(v.sd) ? v.sd : 0.0));
            span_hi = std::max(span_hi, v.value + (std::isfinite(v.sd) ? v.sd : 0.0));
          }
        const double lift = 0.06 * std::max(span_hi - span_lo, 1e-3);
        Series stars;
        stars.style = SeriesStyle::kStars;
        // The legend lists every controller of the report (same colours in every figure).
        std::vector<std::string> legend_keys = legend_panel ? d.keys : keys;
        for (const std::string& key : legend_keys) {
          const auto it = std::find(keys.begin(), keys.end(), key);
          Series bar;
          bar.style = SeriesStyle::kBars;
          bar.label = key;
          bar.colour = PaperColour(key, all_keys);
          bar.bar_width = 0.9 * width;
          if (it != keys.end()) {
            const double off = (static_cast<double>(it - keys.begin()) - (n - 1) / 2.0) * width;
            for (int k = 0; k < 3; ++k)
              for (const auto& v : d.delta_mean[w][k])
                if (v.terrain == terrain && v.key == key) {
                  bar.x.push_back(k + off);
                  bar.y.push_back(v.value);
                }
            panel.series.push_back(bar);
            for (size_t s = 0; s < d.subjects.size(); ++s) {
              Series m;
              m.style = SeriesStyle::kErrorPoints;
              m.colour = bar.colour;
              m.point_type = SubjectPointType(s);
              m.point_size = 1.0;
              const double soff = d.subjects.size() > 1 ? (s - (d.subjects.size() - 1) / 2.0) * 0.6 * width / d.subjects.size() : 0.0;
              for (int k = 0; k < 3; ++k)
                for (const auto& v : d.delta[w][k])
                  if (v.terrain == terrain && v.key == key && v.subject == d.subjects[s]) {
                    m.x.push_back(k + off + soff);
                    m.y.push_back(v.value);
                    m.err.push_back(std::isfinite(v.sd) ? v.sd : 0.0);
                    if (v.star) {
                      stars.x.push_back(k + off + soff);
                      stars.y.push_back(v.value >= 0 ? v.value + (std::isfinite(v.sd) ? v.sd : 0) + lift
                                                     : v.value - (std::isfinite(v.sd) ? v.sd : 0) - 2 * lift);
                    }
                  }
              if (!m.x.empty()) panel.series.push_back(m);
            }
          } else {
            panel.series.push_back(bar);  // legend only
          }
        }
        if (legend_panel) {
          for (size_t s = 0; s < d.subjects.size(); ++s) {
            Series m;
            m.style = SeriesStyle::kPoints;
            m.colour = "#000000";
            m.point_type = SubjectPointType(s);
            m.label = d.subjects[s];
            panel.series.push_back(m);  // legend only: no points
          }
        }
        if (!stars.x.empty()) panel.series.push_back(stars);
        p.panels.push_back(panel);
      }
    }
    out.push_back(p);
  }
  bool any_mos = false;
  for (int k = 0; k < 2; ++k)
    for (int s = 0; s < 2; ++s) any_mos |= !d.mos[k][s].empty();
  if (any_mos) {
    Plot p;
    p.name = name_mos;
    p.rows = 2;
    p.cols = 2;
    p.width_px = 900;
    p.height_px = 680;
    p.top_margin = 0.86;
    p.caption = "Margins of stability per direction and side, each panel on its own axis (" + src +
                "): bars = mean over cycles pooled across subjects, error bars = SD; * = p < " + a + " against TC." +
                (d.stride_rule.empty() ? "" : " Strides: " + d.stride_rule + ".");
    std::vector<std::string> terrains;
    for (int k = 0; k < 2; ++k)
      for (int s = 0; s < 2; ++s)
        for (const auto& v : d.mos[k][s]) AddUnique(&terrains, v.terrain);
    for (int k = 0; k < 2; ++k) {
      for (int s = 0; s < 2; ++s) {
        Panel panel;
        panel.title = std::string(k == 0 ? "MOS_ML" : "MOS_AP") + ", " + kSides[s];
        panel.ylabel = std::string(k == 0 ? "MOS_ML" : "MOS_AP") + " [mm]";
        for (size_t t = 0; t < terrains.size(); ++t) panel.xtics.push_back({terrains[t], static_cast<double>(t)});
        const bool legend_panel = k == 0 && s == 1;
        panel.key = legend_panel ? kSharedKey : "";
        double lo = 1e300, hi = -1e300;
        for (const auto& v : d.mos[k][s]) {
          lo = std::min(lo, v.value - (std::isfinite(v.sd) ? v.sd : 0));
          hi = std::max(hi, v.value + (std::isfinite(v.sd) ? v.sd : 0));
        }
        const double lift = 0.05 * std::max(hi - lo, 1e-3);
        Series stars;
        stars.style = SeriesStyle::kStars;
        for (const std::string& key : d.keys) {
          Series bar;
          bar.style = SeriesStyle::kBars;
          bar.label = key;
          bar.colour = PaperColour(key, all_keys);
          for (size_t t = 0; t < terrains.size(); ++t) {
            const std::vector<std::string> keys = KeysOn(terrains[t], {&d.mos[k][s]});
            const auto it = std::find(keys.begin(), keys.end(), key);
            if (it == keys.end()) continue;
            const double n = static_cast<double>(keys.size());
            const double width = 0.8 / n;
            bar.bar_width = 0.9 * width;
            const double x = t + (static_cast<double>(it - keys.begin()) - (n - 1) / 2.0) * width;
            for (const auto& v : d.mos[k][s])
              if (v.terrain == terrains[t] && v.key == key) {
                bar.x.push_back(x);
                bar.y.push_back(v.value);
                bar.err.push_back(std::isfinite(v.sd) ? v.sd : 0.0);
                if (v.star) {
                  stars.x.push_back(x);
                  stars.y.push_back(v.value + (std::isfinite(v.sd) ? v.sd : 0.0) + lift);
                }
              }
          }
          // Bars narrower than a slot when terrains hold different numbers of controllers: the narrowest.
          if (!bar.x.empty() || legend_panel) panel.series.push_back(bar);
        }
        if (!stars.x.empty()) panel.series.push_back(stars);
        p.panels.push_back(panel);
      }
    }
    out.push_back(p);
  }
  return out;
}

}  // namespace ankletune::reports
