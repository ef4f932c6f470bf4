#include "reports/report.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <functional>
#include <map>
#include <set>
#include <sstream>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "reports/comparison_figures.h"
#include "reports/json_access.h"
#include "reports/lut_figures.h"
#include "reports/paper_style.h"
#include "reports/plot.h"
#include "reports/tables.h"
#include "reports/trial_figures.h"
#include "reports/tuning_figures.h"

namespace ankletune::reports {

using json_access::Fmt;
using json_access::Number;
using json_access::Path;
using json_access::Text;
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
  return PaperColour(controller, all);
}

namespace {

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
  ReportContent c;
  int index = 0;
  const std::function<std::string(const std::string&)> name = [&index](const std::string& stem) {
    return std::to_string(++index) + "_" + stem;
  };
  std::vector<TrialData> trials;
  std::vector<std::pair<std::string, ComparisonData>> comparisons;
  std::vector<TuningData> tunings;
  std::vector<std::string> keys;
  Table rules{"Stride rule of each input (gait/stride_rule.h)", {"result", "kind", "stride rule", "strides detected / dropped / kept"}, {}};
  for (const ResultDir& r : results) {
    const std::string src = r.Label();
    if (r.Has(ResultKind::kAnalysis)) {
      trials.push_back(ReadTrial(r));
      const TrialData& t = trials.back();
      keys.push_back(t.key);
      rules.rows.push_back({src, "analysis", t.stride_rule.empty() ? "not stated" : t.stride_rule,
                            Fmt(t.strides_detected) + " / " + Fmt(t.strides_dropped) + " / " + Fmt(t.strides_kept)});
    }
    if (r.Has(ResultKind::kComparison)) {
      comparisons.emplace_back(src, ReadComparison(r.comparison, options.alpha));
      const ComparisonData& d = comparisons.back().second;
      keys.insert(keys.end(), d.keys.begin(), d.keys.end());
      std::string counts;
      if (const json* ts = Path(r.comparison, {"trials"}); ts && ts->is_array())
        for (const json& t : *ts)
          if (const json* st = Path(t, {"strides"}))
            counts += (counts.empty() ? "" : "; ") + Text(t, {"subject"}) + " " + Text(t, {"controller"}) + " " +
                      Text(t, {"terrain"}) + ": " + Fmt(Number(*st, {"detected"})) + " / " +
                      Fmt(Number(*st, {"dropped_first"})) + " / " + Fmt(Number(*st, {"kept"}));
      rules.rows.push_back({src, "comparison", d.stride_rule.empty() ? "not stated" : d.stride_rule, counts});
    }
    if (r.Has(ResultKind::kTuning)) {
      tunings.push_back(ReadTuning(r));
      rules.rows.push_back({src, "tuning", tunings.back().stride_rule.empty() ? "not stated" : tunings.back().stride_rule, ""});
    }
  }
  {
    std::vector<std::string> stated;
    for (const auto& row : rules.rows)
      if (row[2] != "not stated" && std::find(stated.begin(), stated.end(), row[2]) == stated.end()) stated.push_back(row[2]);
    if (stated.size() > 1) {
      std::string all;
      for (const auto& s : stated) all += (all.empty() ? "'" : "', '") + s;
      c.notes.push_back("the inputs were analysed with different stride rules (" + all +
                        "'): their numbers for the same session differ");
    }
  }
  auto add = [&](const std::vector<Plot>& plots) {
    for (const Plot& p : plots) c.figures.push_back(Render(p));
  };
  // Per terrain, then per direction, then per trial; the study-level ones last.
  add(MomentAnglePlots(trials, keys, name, &c.notes));
  add(DivergencePlots(trials, keys, name, &c.notes));
  for (const TrialData& t : trials) add(TrialPlots(t, keys, name, &c.notes));
  std::vector<Table> tables;
  for (const auto& [src, d] : comparisons) {
    const std::string delta_name = name("delta_lambda");
    const std::string mos_name = name("mos_bars");
    const std::vector<Plot> plots = ComparisonPlots(d, delta_name, mos_name, src, options.alpha, keys);
    bool delta = false, mos = false;
    for (const Plot& p : plots) {
      delta |= p.name.find("delta_lambda") != std::string::npos;
      mos |= p.name.find("mos_bars") != std::string::npos;
    }
    if (!delta) c.notes.push_back("Δλ bars (" + src + ") skipped: no trial with a finite Δλ");
    if (!mos) c.notes.push_back("MOS bars (" + src + ") skipped: no margins in the comparison");
    add(plots);
  }
  for (const ResultDir& r : results) {
    if (r.Has(ResultKind::kComparison))
      for (const Table& t : ComparisonTables(r.comparison, options.alpha)) tables.push_back(t);
  }
  const Table sensitivity = SensitivityTable(trials);
  if (!sensitivity.rows.empty()) tables.push_back(sensitivity);
  for (const ResultDir& r : results)
    if (r.Has(ResultKind::kLut)) {
      const std::vector<Figure> f = LutFigures(r, name, &c.notes);
      c.figures.insert(c.figures.end(), f.begin(), f.end());
    }
  for (const TuningData& t : tunings) {
    add(TuningPlots(t, name, &c.notes));
    for (const Table& x : TuningTables(t, options.alpha)) tables.push_back(x);
  }
  if (!rules.rows.empty()) tables.push_back(rules);
  for (const Table& t : tables) {
    c.markdown += MarkdownTable(t) + "\n";
    c.tables_html += HtmlTable(t);
  }
  return c;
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
