#include "reports/tuning_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <nlohmann/json.hpp>

#include "reports/json_access.h"

namespace ankletune::reports {

using json_access::Fmt;
using json_access::kNaN;
using json_access::Number;
using json_access::Path;
using json_access::Text;
using nlohmann::json;

namespace {

constexpr const char* kKd = "K_d_nm_per_deg";
// Costs spanning less than this factor are drawn on a linear axis.
constexpr double kLogCostSpan = 20.0;

std::string Where(const TuningData& d, const TuningRunData& r) { return r.terrain + " (" + d.src + ")"; }

}  // namespace

std::string TuningTerrainTitle(const std::vector<std::string>& terrains) {
  auto one = [](const std::string& t) {
    if (t == "rigid" || t == "synthetic" || t.empty()) return t.empty() ? std::string("?") : t;
    const bool numeric = t.find_first_not_of("0123456789.") == std::string::npos;
    return numeric ? t + " kN/m" : t;
  };
  if (terrains.empty()) return "?";
  if (terrains.size() == 1) return one(terrains[0]);
  std::string s;
  for (size_t i = 0; i < terrains.size(); ++i) s += (i ? " + " : "") + one(terrains[i]);
  return s + " (shared)";
}

TuningData ReadTuning(const ResultDir& r) {
  TuningData d;
  d.src = r.Label();
  d.stride_rule = Text(r.tuning, {"stride_rule", "text"});
  d.job_sha = Text(r.tuning, {"job_sha"});
  const json* runs = Path(r.tuning, {"runs"});
  if (!runs || !runs->is_array()) {
    d.problems.push_back("Tuning figures (" + d.src + ") skipped: result.json 'runs' is not an array");
    return d;
  }
  for (const json& run : *runs) {
    TuningRunData x;
    std::vector<std::string> terrains;
    if (const json* t = Path(run, {"terrains"}); t && t->is_array())
      for (const json& e : *t)
        if (e.is_string()) terrains.push_back(e.get<std::string>());
    x.terrain = TuningTerrainTitle(terrains);
    if (const json* opt = Path(run, {"optimum"}); opt && opt->is_object())
      for (auto it = opt->begin(); it != opt->end(); ++it)
        if (it.value().is_number()) x.variables.push_back(it.key());
    // K_d first: the variable the landscape puts on its x axis.
    // Then the feedback gain K, then the rest (B_d, q_e offset) in name order.
    std::stable_partition(x.variables.begin(), x.variables.end(), [](const std::string& v) { return v == "K"; });
    std::stable_partition(x.variables.begin(), x.variables.end(), [](const std::string& v) { return v == kKd; });
    for (const auto& v : x.variables) x.optimum.push_back(Number(run, {"optimum", v.c_str()}));
    x.x.resize(x.variables.size());
    if (const json* h = Path(run, {"history"}); h && h->is_array())
      for (const json& e : *h) {
        const double c = Number(e, {"cost"}), i = Number(e, {"index"});
        if (!std::isfinite(c) || !std::isfinite(i)) continue;
        x.index.push_back(i);
        x.cost.push_back(c);
        for (size_t v = 0; v < x.variables.size(); ++v) x.x[v].push_back(Number(e, {x.variables[v].c_str()}));
      }
    if (const json* c = Path(run, {"cost"}); c && c->is_object())
      for (auto it = c->begin(); it != c->end(); ++it)
        if (it.value().is_number()) x.costs.emplace_back(it.key(), it.value().get<double>());
    if (const json* f = Path(run, {"fresh_seed_statistics"}); f && f->is_object())
      for (auto it = f->begin(); it != f->end(); ++it)
        if (const json* lines = Path(it.value(), {"summary"}); lines && lines->is_array())
          for (const json& line : *lines)
            if (line.is_string()) x.fresh_seed_summary.emplace_back(it.key(), line.get<std::string>());
    d.runs.push_back(x);
  }
  return d;
}

std::vector<Plot> TuningPlots(const TuningData& d, const std::function<std::string(const std::string&)>& name,
                              std::vector<std::string>* notes) {
  std::vector<Plot> out;
  for (const std::string& p : d.problems) notes->push_back(p);
  for (const TuningRunData& r : d.runs) {
    if (r.cost.empty()) {
      notes->push_back("Tuning history (" + Where(d, r) + ") skipped: no evaluation with a finite cost");
      continue;
    }
    const double lo = *std::min_element(r.cost.begin(), r.cost.end());
    const double hi = *std::max_element(r.cost.begin(), r.cost.end());
    {
      Plot p;
      p.name = name("tuning_history");
      p.caption = "Tuning history, " + Where(d, r) + ": cost per evaluation and best so far.";
      Panel panel;
      panel.title = "Tuning, " + r.terrain;
      panel.xlabel = "evaluation";
      panel.ylabel = "cost J";
      panel.key = "below center horizontal";
      panel.log_y = lo > 0.0 && hi / lo > kLogCostSpan;
      Series ev, best;
      ev.style = SeriesStyle::kPoints;
      ev.colour = "#0072b2";
      ev.label = "evaluation";
      best.style = SeriesStyle::kSteps;
      best.colour = "#d55e00";
      best.label = "best so far";
      double b = std::numeric_limits<double>::infinity();
      for (size_t i = 0; i < r.cost.size(); ++i) {
        b = std::min(b, r.cost[i]);
        ev.x.push_back(r.index[i]);
        ev.y.push_back(r.cost[i]);
        best.x.push_back(r.index[i]);
        best.y.push_back(b);
      }
      panel.series = {ev, best};
      p.panels = {panel};
      out.push_back(p);
    }
    if (r.variables.empty()) {
      notes->push_back("Cost landscape (" + Where(d, r) + ") skipped: no evaluated point carries the tuned variables");
      continue;
    }
    Plot p;
    p.name = name("cost_landscape");
    if (r.variables.size() == 1) {
      p.caption = "Cost landscape, " + Where(d, r) + ": cost of each evaluated " + r.variables[0] + "; dashed = optimum.";
      Panel panel;
      panel.title = "Cost landscape, " + r.terrain;
      panel.xlabel = r.variables[0];
      panel.ylabel = "cost J";
      panel.log_y = lo > 0.0 && hi / lo > kLogCostSpan;
      Series ev;
      ev.style = SeriesStyle::kPoints;
      ev.colour = "#0072b2";
      ev.label = "evaluation";
      ev.point_size = 1.4;
      ev.x = r.x[0];
      ev.y = r.cost;
      panel.series = {ev};
      if (std::isfinite(r.optimum[0])) {
        panel.vertical_lines = {r.optimum[0]};
        panel.vertical_label = "optimum";
      }
      p.panels = {panel};
    } else {
      p.caption = "Cost landscape, " + Where(d, r) + ": " + r.variables[0] +
                  " against each other tuned variable, evaluated points coloured by cost J (colour bar); cross = optimum.";
      p.cols = static_cast<int>(r.variables.size() - 1);
      p.width_px = std::max(720, 480 * p.cols);
      for (size_t v = 1; v < r.variables.size(); ++v) {
        Panel panel;
        panel.title = r.terrain + ": " + r.variables[0] + " × " + r.variables[v];
        panel.xlabel = r.variables[0];
        panel.ylabel = r.variables[v];
        panel.cblabel = "cost J";
        panel.cbmin = lo;
        panel.cbmax = hi;
        panel.colour_box = v + 1 == r.variables.size();  // one bar for all panels: the same costs
        // No key: inside the axes its sample cross sat on evaluated points
        // in the corner and read as an optimum there, and below them it
        // overprints the x label (the multiplot's margins are fixed). The
        // caption says what the cross is, the colour bar what the colours are.
        panel.key = "";
        Series ev, opt;
        ev.style = SeriesStyle::kPalettePoints;
        ev.point_size = 1.4;
        ev.x = r.x[0];
        ev.y = r.x[v];
        ev.z = r.cost;
        opt.style = SeriesStyle::kPoints;
        opt.point_type = 2;
        opt.point_size = 3;
        opt.colour = "#d55e00";
        opt.label = "optimum";
        opt.x = {r.optimum[0]};
        opt.y = {r.optimum[v]};
        panel.series = {ev, opt};
        p.panels.push_back(panel);
      }
    }
    out.push_back(p);
  }
  return out;
}

std::vector<Table> TuningTables(const TuningData& d, double alpha) {
  std::vector<Table> out;
  (void)alpha;
  for (const TuningRunData& r : d.runs) {
    if (r.costs.empty() && r.variables.empty()) continue;
    Table o{"Tuned optimum, " + Where(d, r), {"variable", "value"}, {}};
    for (size_t v = 0; v < r.variables.size(); ++v) {
      char b[32];
      std::snprintf(b, sizeof(b), "%.3f", r.optimum[v]);
      o.rows.push_back({r.variables[v], b});
    }
    Table t{"Tuning cost, " + Where(d, r) + " (re-measured on fresh seeds)", {"setting", "cost J"}, {}};
    for (const auto& [k, v] : r.costs) {
      char b[32];
      std::snprintf(b, sizeof(b), "%.4f", v);
      t.rows.push_back({k, b});
    }
    out.push_back(o);
    out.push_back(t);
    if (!r.fresh_seed_summary.empty()) {
      // The tuned set against each reference with its uncertainty
      // (tuning/fresh_seed_stats.h wrote the sentences).
      Table f{"Tuned set on fresh seeds, " + Where(d, r) + " (paired t-test)", {"terrain", "tuned"}, {}};
      for (const auto& [terrain, line] : r.fresh_seed_summary) f.rows.push_back({terrain, line});
      out.push_back(f);
    }
  }
  return out;
}

}  // namespace ankletune::reports
