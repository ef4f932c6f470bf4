// Session analysis: pipeline, events, strides, mean curves, phase portraits,
// and the analysis.json document (fields in gait/README.md).
#include "gait/analysis.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ankletune_version.h"
#include "datasets/input_error.h"
#include "datasets/units.h"
#include "gait/stability.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;
using datasets::units::kDegPerRad;
using nlohmann::json;

const char* SideName(int side) { return side == 0 ? "left" : "right"; }

// JSON has no NaN: missing values are null.
json Num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json Nums(const std::vector<double>& v, double scale = 1.0) {
  json a = json::array();
  for (double x : v) a.push_back(Num(x * scale));
  return a;
}

// Unfilled marker gaps (NaN runs) in the markers the analysis uses.
std::vector<std::pair<double, double>> GapIntervals(const datasets::Session& s) {
  std::vector<std::pair<double, double>> out;
  const auto& t = s.markers.time_s;
  for (const char* role : datasets::kMarkerRoles) {
    const datasets::MarkerTrajectory* m = s.MarkerForRole(role);
    if (m == nullptr) continue;
    size_t k = 0;
    const size_t n = std::min(t.size(), m->position_m.size());
    while (k < n) {
      const auto& p = m->position_m[k];
      if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
        ++k;
        continue;
      }
      const size_t start = k;
      while (k < n && !(std::isfinite(m->position_m[k].x) && std::isfinite(m->position_m[k].y) &&
                        std::isfinite(m->position_m[k].z))) {
        ++k;
      }
      out.emplace_back(t[start], t[k - 1]);
    }
  }
  return out;
}

EventMethod AutoMethod(const PreprocessedSession& pre) {
  if (HasChannelsFor(pre, EventMethod::kForceMat)) return EventMethod::kForceMat;
  if (HasChannelsFor(pre, EventMethod::kMarkers)) return EventMethod::kMarkers;
  return EventMethod::kProsthesisLog;
}

std::string CountReasons(const std::vector<Stride>& strides) {
  std::vector<std::pair<std::string, size_t>> counts;
  for (const Stride& s : strides) {
    if (s.kept) continue;
    // Group by the reason's leading words (numbers differ per stride).
    std::string key = s.exclusion_reason.substr(0, s.exclusion_reason.find_first_of("0123456789"));
    auto it = std::find_if(counts.begin(), counts.end(),
                           [&](const auto& c) { return c.first == key; });
    if (it == counts.end()) counts.emplace_back(key, 1);
    else ++it->second;
  }
  std::ostringstream m;
  for (size_t i = 0; i < counts.size(); ++i) {
    m << (i ? "; " : "") << counts[i].second << "x '" << counts[i].first << "...'";
  }
  return m.str();
}

json StrideJson(const Stride& s) {
  json j;
  j["side"] = SideName(static_cast<int>(s.side));
  j["start_s"] = s.start_s;
  j["end_s"] = s.end_s;
  j["duration_s"] = s.duration_s();
  j["toe_off_s"] = Num(s.toe_off_s);
  j["toe_off_pct"] = Num(100.0 * (s.toe_off_s - s.start_s) / s.duration_s());
  if (!s.kept) j["reason"] = s.exclusion_reason;
  return j;
}

json CurveJson(const MeanCurve& c, double scale) {
  return json{{"mean", Nums(c.mean, scale)}, {"sd", Nums(c.sd, scale)}, {"n", c.n}};
}

double Range(const std::vector<double>& v) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double x : v) {
    if (!std::isfinite(x)) continue;
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  return hi > lo ? hi - lo : std::nan("");
}

std::string Csv(const std::vector<std::string>& header,
                const std::vector<std::vector<std::string>>& rows) {
  std::string out;
  for (size_t i = 0; i < header.size(); ++i) out += (i ? "," : "") + header[i];
  out += "\n";
  for (const auto& r : rows) {
    for (size_t i = 0; i < r.size(); ++i) out += (i ? "," : "") + r[i];
    out += "\n";
  }
  return out;
}

std::string Cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.9g", v.get<double>());
    return buf;
  }
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
  }
  return v.dump();
}

}  // namespace

bool AnalysisOptions::IsValid(std::string* error) const {
  std::string why;
  if (!pipeline.IsValid(&why) || !event_options.IsValid(&why) || !strides.IsValid(&why)) {
    if (error) *error = why;
    return false;
  }
  if (cycle_points < 2) {
    if (error) *error = "cycle_points = " + std::to_string(cycle_points) + ", expected >= 2";
    return false;
  }
  if (min_kept_strides < 1) {
    if (error) *error = "min_kept_strides = 0, expected >= 1";
    return false;
  }
  return true;
}

SessionAnalysis RunAnalysis(const datasets::Session& session, const AnalysisOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) throw InputError("analysis options: " + why);
  SessionAnalysis a;
  a.pre = Preprocess(session, options.pipeline);
  a.method = options.events ? *options.events : AutoMethod(a.pre);
  a.events = DetectEvents(a.pre, a.method, options.event_options);

  StrideOptions so = options.strides;
  const std::vector<std::pair<double, double>> gaps = GapIntervals(session);
  so.gap_intervals_s.insert(so.gap_intervals_s.end(), gaps.begin(), gaps.end());
  for (int side = 0; side < 2; ++side) {
    a.strides[side] = SegmentStrides(a.events, static_cast<datasets::Side>(side), so);
    a.report[side] = Summarise(a.strides[side], so);
  }
  const int ps = static_cast<int>(session.meta.subject.prosthetic_side);
  if (a.report[ps].kept < options.min_kept_strides) {
    std::ostringstream m;
    m << "only " << a.report[ps].kept << " strides kept on the " << SideName(ps)
      << " (prosthetic) side with --events " << ToString(a.method) << " ("
      << a.report[ps].total << " detected, first " << so.drop_first
      << " dropped); at least " << options.min_kept_strides << " needed";
    const std::string reasons = CountReasons(a.strides[ps]);
    if (!reasons.empty()) m << "; excluded: " << reasons;
    throw InputError(m.str());
  }

  if (!a.pre.prosthesis_time_s.empty()) {
    for (const Stride& s : a.strides[ps]) {
      if (!s.kept) continue;
      const double stance_end = s.start_s + so.stance_fraction * s.duration_s();
      a.stance.angle_rad.push_back(NormaliseCycle(a.pre.prosthesis_time_s, a.pre.ankle_angle_rad,
                                                  s.start_s, stance_end, 101));
      a.stance.moment_nm.push_back(NormaliseCycle(a.pre.prosthesis_time_s, a.pre.ankle_moment_nm,
                                                  s.start_s, stance_end, 101));
    }
    if (session.meta.controller.kind == datasets::ControllerKind::kAdmittance) {
      a.stance.k_d_nm_per_rad = session.meta.controller.k_d_nm_per_rad;
    }
  }
  return a;
}

json AnalyzeSession(const datasets::Session& session, const AnalysisOptions& options) {
  const SessionAnalysis a = RunAnalysis(session, options);
  const datasets::SessionMeta& meta = session.meta;
  const int ps = static_cast<int>(meta.subject.prosthetic_side);
  const size_t np = options.cycle_points;
  json out;
  out["tool_version"] = ANKLETUNE_VERSION;
  out["warnings"] = json::array();

  {
    json s;
    s["subject"] = meta.subject.id;
    s["mass_kg"] = meta.subject.mass_kg;
    s["prosthetic_side"] = SideName(ps);
    s["controller"] = datasets::ToString(meta.controller.kind);
    if (meta.controller.kind == datasets::ControllerKind::kAdmittance) {
      s["k_d_nm_per_deg"] = datasets::units::NmPerRadToNmPerDeg(meta.controller.k_d_nm_per_rad);
    }
    s["terrain_k_left_kn_per_m"] = Num(datasets::units::NPerMToKnPerM(meta.terrain.k_left_n_per_m));
    s["terrain_k_right_kn_per_m"] =
        Num(datasets::units::NPerMToKnPerM(meta.terrain.k_right_n_per_m));
    s["speed_m_per_s"] = meta.speed_m_per_s;
    s["source"] = meta.source;
    out["session"] = s;
  }

  {
    json e;
    e["method"] = ToString(a.method);
    for (int side = 0; side < 2; ++side) {
      e["foot_strikes"][SideName(side)] = Nums(a.events.foot_strike_s[side]);
      e["toe_offs"][SideName(side)] = Nums(a.events.toe_off_s[side]);
    }
    out["events"] = e;
  }

  // Agreement of the chosen method with every other available one.
  {
    json agreement = json::array();
    for (EventMethod other :
         {EventMethod::kForceMat, EventMethod::kMarkers, EventMethod::kProsthesisLog}) {
      if (other == a.method || !HasChannelsFor(a.pre, other)) continue;
      GaitEvents ev;
      try {
        ev = DetectEvents(a.pre, other, options.event_options);
      } catch (const InputError& err) {
        out["warnings"].push_back(std::string("event agreement with ") + ToString(other) +
                                  " skipped: " + err.what());
        continue;
      }
      for (const EventAgreement& r : CompareEvents(a.method, a.events, other, ev)) {
        agreement.push_back({{"reference", ToString(r.a)},
                             {"other", ToString(r.b)},
                             {"side", r.side},
                             {"kind", r.kind},
                             {"n_reference", r.n_a},
                             {"n_other", r.n_b},
                             {"matched", r.matched},
                             {"median_abs_diff_ms", 1e3 * r.median_abs_diff_s},
                             {"max_abs_diff_ms", 1e3 * r.max_abs_diff_s},
                             {"mean_diff_ms", 1e3 * r.mean_diff_s}});
      }
    }
    // Events recorded with the session (events.csv: C3D imports,
    // simulations) are the reference a lab trusts: compare against them too.
    if (!session.recorded_events.empty()) {
      const GaitEvents recorded = FromRecorded(session.recorded_events);
      for (const EventAgreement& r : CompareEvents(a.method, a.events, a.method, recorded)) {
        agreement.push_back({{"reference", ToString(r.a)},
                             {"other", "recorded"},
                             {"side", r.side},
                             {"kind", r.kind},
                             {"n_reference", r.n_a},
                             {"n_other", r.n_b},
                             {"matched", r.matched},
                             {"median_abs_diff_ms", 1e3 * r.median_abs_diff_s},
                             {"max_abs_diff_ms", 1e3 * r.max_abs_diff_s},
                             {"mean_diff_ms", 1e3 * r.mean_diff_s}});
      }
    }
    if (options.events && *options.events == EventMethod::kProsthesisLog) {
      out["warnings"].push_back(
          "--events prosthesis finds events on the prosthetic side only; the other side has no "
          "strides");
    }
    out["event_agreement"] = agreement;
  }

  {
    json st;
    st["kept"] = json::array();
    st["excluded"] = json::array();
    for (int side = 0; side < 2; ++side) {
      for (const Stride& s : a.strides[side]) {
        (s.kept ? st["kept"] : st["excluded"]).push_back(StrideJson(s));
      }
      const StrideReport& r = a.report[side];
      st["summary"][SideName(side)] = {{"detected", r.total},
                                       {"kept", r.kept},
                                       {"asked", r.asked},
                                       {"dropped_first", options.strides.drop_first},
                                       {"reduction", r.reduction}};
      if (!r.reduction.empty()) {
        out["warnings"].push_back(std::string(SideName(side)) + " side: " + r.reduction);
      }
    }
    st["stance_fraction"] = options.strides.stance_fraction;
    out["strides"] = st;
  }

  // Prosthetic-ankle curves over the kept strides (cycle time-normalised).
  const bool have_ankle = !a.pre.prosthesis_time_s.empty();
  if (have_ankle) {
    std::vector<std::vector<double>> angle, moment, velocity;
    std::vector<double> toe_off_pct;
    for (const Stride& s : a.strides[ps]) {
      if (!s.kept) continue;
      angle.push_back(NormaliseCycle(a.pre.prosthesis_time_s, a.pre.ankle_angle_rad, s.start_s,
                                     s.end_s, np));
      moment.push_back(NormaliseCycle(a.pre.prosthesis_time_s, a.pre.ankle_moment_nm, s.start_s,
                                      s.end_s, np));
      velocity.push_back(NormaliseCycle(a.pre.prosthesis_time_s, a.pre.ankle_velocity_rad_per_s,
                                        s.start_s, s.end_s, np));
      if (std::isfinite(s.toe_off_s)) toe_off_pct.push_back(100.0 * (s.toe_off_s - s.start_s) / s.duration_s());
    }
    std::vector<double> pct(np);
    for (size_t i = 0; i < np; ++i) pct[i] = 100.0 * static_cast<double>(i) / static_cast<double>(np - 1);
    const MeanCurve ma = MeanAcross(angle), mm = MeanAcross(moment), mv = MeanAcross(velocity);
    double to_mean = 0.0;
    for (double v : toe_off_pct) to_mean += v;
    json mc;
    mc["side"] = SideName(ps);
    mc["cycle_pct"] = pct;
    mc["ankle_angle_deg"] = CurveJson(ma, kDegPerRad);
    mc["ankle_moment_nm"] = CurveJson(mm, 1.0);
    mc["ankle_velocity_deg_per_s"] = CurveJson(mv, kDegPerRad);
    mc["stance_end_pct"] = 100.0 * options.strides.stance_fraction;
    mc["detected_toe_off_pct"] =
        toe_off_pct.empty() ? json(nullptr) : json(to_mean / static_cast<double>(toe_off_pct.size()));
    out["mean_curves"] = mc;

    // Phase portrait: per-cycle orbits, the mean orbit, variability per phase.
    json pp;
    pp["side"] = SideName(ps);
    pp["cycle_pct"] = pct;
    json cycles = json::array();
    for (size_t c = 0; c < angle.size(); ++c) {
      cycles.push_back({{"angle_deg", Nums(angle[c], kDegPerRad)},
                        {"velocity_deg_per_s", Nums(velocity[c], kDegPerRad)}});
    }
    pp["cycles"] = cycles;
    pp["mean"] = {{"angle_deg", Nums(ma.mean, kDegPerRad)},
                  {"velocity_deg_per_s", Nums(mv.mean, kDegPerRad)}};
    const double range_q = Range(ma.mean), range_v = Range(mv.mean);
    std::vector<double> normalised(np, std::nan(""));
    double sum = 0.0;
    size_t count = 0;
    for (size_t i = 0; i < np; ++i) {
      const double v = std::hypot(ma.sd[i] / range_q, mv.sd[i] / range_v);
      normalised[i] = v;
      if (std::isfinite(v)) {
        sum += v;
        ++count;
      }
    }
    pp["variability"] = {{"angle_sd_deg", Nums(ma.sd, kDegPerRad)},
                         {"velocity_sd_deg_per_s", Nums(mv.sd, kDegPerRad)},
                         {"normalised", Nums(normalised)},
                         {"mean_normalised", count ? json(sum / static_cast<double>(count)) : json(nullptr)}};
    out["phase_portrait"] = pp;
  } else {
    out["warnings"].push_back("no prosthesis log: no ankle curves, quasi-stiffness or phase portrait");
  }

  if (have_ankle && options.quasi_stiffness) {
    out["quasi_stiffness"] = options.quasi_stiffness(a.stance);
  } else {
    out["quasi_stiffness"] = {
        {"computed", false},
        {"reason", have_ankle ? "no quasi-stiffness estimator was given (AnalysisOptions)"
                              : "no prosthesis log"}};
  }

  // ---- STABILITY: the stability measures (gait/stability.h) append their
  // ---- com / mos / lyapunov fields here, from the same SessionAnalysis `a`.
  if (options.stability) {
    AppendStability(a, &out);
  } else {
    out["stability"] = {{"computed", false}, {"reason", "skipped (AnalysisOptions::stability)"}};
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> AnalysisCsvs(const json& an) {
  std::vector<std::pair<std::string, std::string>> files;
  {
    std::vector<std::vector<std::string>> rows;
    for (const json& s : an.at("strides").at("kept"))
      rows.push_back({Cell(s["side"]), Cell(s["start_s"]), Cell(s["end_s"]),
                      Cell(s["duration_s"]), Cell(s["toe_off_s"]), "1", ""});
    for (const json& s : an.at("strides").at("excluded"))
      rows.push_back({Cell(s["side"]), Cell(s["start_s"]), Cell(s["end_s"]),
                      Cell(s["duration_s"]), Cell(s["toe_off_s"]), "0", Cell(s["reason"])});
    std::sort(rows.begin(), rows.end(), [](const auto& x, const auto& y) {
      return std::make_pair(x[0], std::stod(x[1])) < std::make_pair(y[0], std::stod(y[1]));
    });
    files.emplace_back("strides.csv", Csv({"side", "start_s", "end_s", "duration_s", "toe_off_s",
                                           "kept", "reason"}, rows));
  }
  {
    std::vector<std::vector<std::string>> rows;
    const json& fs = an.at("events").at("foot_strikes");
    const json& to = an.at("events").at("toe_offs");
    for (const char* side : {"left", "right"}) {
      for (const json& t : fs.at(side)) rows.push_back({Cell(t), side, "foot_strike"});
      for (const json& t : to.at(side)) rows.push_back({Cell(t), side, "toe_off"});
    }
    std::sort(rows.begin(), rows.end(),
              [](const auto& x, const auto& y) { return std::stod(x[0]) < std::stod(y[0]); });
    files.emplace_back("events.csv", Csv({"time_s", "side", "kind"}, rows));
  }
  if (an.contains("mean_curves")) {
    const json& mc = an["mean_curves"];
    std::vector<std::vector<std::string>> rows;
    for (size_t i = 0; i < mc["cycle_pct"].size(); ++i) {
      rows.push_back({Cell(mc["cycle_pct"][i]), Cell(mc["ankle_angle_deg"]["mean"][i]),
                      Cell(mc["ankle_angle_deg"]["sd"][i]), Cell(mc["ankle_moment_nm"]["mean"][i]),
                      Cell(mc["ankle_moment_nm"]["sd"][i]),
                      Cell(mc["ankle_velocity_deg_per_s"]["mean"][i]),
                      Cell(mc["ankle_velocity_deg_per_s"]["sd"][i])});
    }
    files.emplace_back("mean_curves.csv",
                       Csv({"cycle_pct", "angle_mean_deg", "angle_sd_deg", "moment_mean_nm",
                            "moment_sd_nm", "velocity_mean_deg_per_s", "velocity_sd_deg_per_s"},
                           rows));
  }
  if (an.contains("phase_portrait")) {
    const json& pp = an["phase_portrait"];
    std::vector<std::vector<std::string>> rows;
    for (size_t i = 0; i < pp["cycle_pct"].size(); ++i) {
      rows.push_back({Cell(pp["cycle_pct"][i]), Cell(pp["mean"]["angle_deg"][i]),
                      Cell(pp["mean"]["velocity_deg_per_s"][i]),
                      Cell(pp["variability"]["angle_sd_deg"][i]),
                      Cell(pp["variability"]["velocity_sd_deg_per_s"][i]),
                      Cell(pp["variability"]["normalised"][i])});
    }
    files.emplace_back("phase_portrait.csv",
                       Csv({"cycle_pct", "angle_mean_deg", "velocity_mean_deg_per_s",
                            "angle_sd_deg", "velocity_sd_deg_per_s", "normalised_variability"},
                           rows));
  }
  const json& qs = an.at("quasi_stiffness");
  if (qs.contains("curve")) {
    std::vector<std::vector<std::string>> rows;
    for (const json& r : qs["curve"]) {
      rows.push_back({Cell(r["stance_pct"]), Cell(r["value"]), Cell(r["ci_low"]),
                      Cell(r["ci_high"])});
    }
    files.emplace_back("quasi_stiffness.csv",
                       Csv({"stance_pct", "quasi_stiffness_nm_per_deg", "ci_low_nm_per_deg",
                            "ci_high_nm_per_deg"},
                           rows));
  }
  return files;
}

}  // namespace ankletune::gait
