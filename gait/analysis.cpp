// Session analysis: pipeline, events, strides, mean curves, phase portraits,
// and the analysis.json document (fields in gait/README.md).
#include "gait/analysis.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include "ankletune_version.h"
#include "datasets/input_error.h"
#include "datasets/units.h"
#include "gait/com.h"
#include "gait/lyapunov.h"
#include "gait/mos.h"
#include "gait/signal.h"
#include "gait/stability.h"
#include "gait/statistics.h"
#include "gait/analysis_json.h"
#include "gait/analysis_steps.h"
#include "gait/compare.h"
#include "gait/controlled_dorsiflexion.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;
using datasets::units::kDegPerRad;
using nlohmann::json;

using analysis_json::Num;
using analysis_json::Nums;
using analysis_json::SideName;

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

// One method-against-reference row of events.agreement.
json AgreementJson(const EventAgreement& r, const std::string& other) {
  return {{"reference", ToString(r.a)},
          {"other", other},
          {"side", r.side},
          {"kind", r.kind},
          {"n_reference", r.n_a},
          {"n_other", r.n_b},
          {"matched", r.matched},
          {"median_abs_diff_ms", 1e3 * r.median_abs_diff_s},
          {"max_abs_diff_ms", 1e3 * r.max_abs_diff_s},
          {"mean_diff_ms", 1e3 * r.mean_diff_s}};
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
  a.xcom_ap_form = options.xcom_ap_form
                       ? *options.xcom_ap_form
                       : ParseXcomApForm(session.meta.mos_ap, "session.toml mos_ap");
  a.method = options.events ? *options.events : AutoMethod(a.pre);
  a.events = DetectEvents(a.pre, a.method, options.event_options);

  StrideOptions so = options.strides;
  const std::vector<std::pair<double, double>> gaps = GapIntervals(session);
  so.gap_intervals_s.insert(so.gap_intervals_s.end(), gaps.begin(), gaps.end());
  const auto segment = [&so](SessionAnalysis* x) {
    for (int side = 0; side < 2; ++side) {
      x->strides[side] = SegmentStrides(x->events, static_cast<datasets::Side>(side), so);
      x->report[side] = Summarise(x->strides[side], so);
    }
  };
  segment(&a);
  const int ps = static_cast<int>(session.meta.subject.prosthetic_side);
  // A treadmill whose feet cross the belts: the import cannot give the load
  // of a double support on one belt to either foot (NaN), and no force-mat
  // strike is placed inside it, so the force mat misses strikes the markers
  // still see.
  if (!options.events && a.method == EventMethod::kForceMat &&
      a.report[ps].kept < options.min_kept_strides && HasChannelsFor(a.pre, EventMethod::kMarkers)) {
    SessionAnalysis m;
    m.method = EventMethod::kMarkers;
    bool usable = true;
    try {
      m.events = DetectEvents(a.pre, m.method, options.event_options);
      segment(&m);
    } catch (const InputError&) {
      usable = false;
    }
    if (usable && m.report[ps].kept > a.report[ps].kept) {
      a.method_note = "events from markers: the force mat gives " + std::to_string(a.report[ps].kept) +
                      " kept " + SideName(ps) + " strides (" + std::to_string(a.report[ps].total) +
                      " detected; no strike is placed where the import could not give the load "
                      "to one foot), the markers " +
                      std::to_string(m.report[ps].kept);
      a.method = m.method;
      a.events = m.events;
      for (int side = 0; side < 2; ++side) {
        a.strides[side] = std::move(m.strides[side]);
        a.report[side] = m.report[side];
      }
    }
  }
  if (a.report[ps].kept < options.min_kept_strides) {
    std::ostringstream m;
    m << "only " << a.report[ps].kept << (a.report[ps].kept == 1 ? " stride" : " strides")
      << " kept on the " << SideName(ps)
      << " (prosthetic) side with --events " << ToString(a.method) << " ("
      << a.report[ps].total << " detected, first " << a.report[ps].dropped_first
      << " dropped); at least " << options.min_kept_strides << " needed";
    const std::string reasons = CountReasons(a.strides[ps]);
    if (!reasons.empty()) m << "; excluded: " << reasons;
    if (!options.allow_short_trial) throw InputError(m.str());
    a.short_trial = m.str();
    return a;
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
    // The labels comparison.json uses (gait/compare.h), for the report.
    s["terrain_label"] = TerrainLabel(meta.terrain);
    s["controller_label"] = ControllerLabel(meta.controller);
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
        agreement.push_back(AgreementJson(r, ToString(r.b)));
      }
    }
    // Events recorded with the session (events.csv: C3D imports,
    // simulations) are the reference a lab trusts: compare against them too.
    if (!session.recorded_events.empty() && a.method != EventMethod::kRecorded) {
      const GaitEvents recorded = FromRecorded(session.recorded_events);
      for (const EventAgreement& r : CompareEvents(a.method, a.events, a.method, recorded)) {
        agreement.push_back(AgreementJson(r, "recorded"));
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
                                       {"dropped_first", r.dropped_first},
                                       {"reduction", r.reduction}};
      if (!r.drop_note.empty()) {
        st["summary"][SideName(side)]["drop_note"] = r.drop_note;
        out["warnings"].push_back(std::string(SideName(side)) + " side: " + r.drop_note);
      }
      if (!r.reduction.empty()) {
        out["warnings"].push_back(std::string(SideName(side)) + " side: " + r.reduction);
      }
    }
    st["drop_first_auto"] = options.strides.drop_first_auto;
    st["rule"] = StrideRuleJson(options.strides);
    st["stance_fraction"] = options.strides.stance_fraction;
    out["strides"] = st;
  }

  if (!a.method_note.empty()) out["warnings"].push_back(a.method_note);
  out["events"]["method_note"] = a.method_note;
  const bool short_trial = !a.short_trial.empty();
  if (short_trial) {
    out["short_trial"] = {
        {"reason", a.short_trial},
        {"available", "events, event agreement, strides, l (com.l_m), CoM / XcoM / MOS per foot "
                      "contact (steps, mos)"},
        {"not_available", "mean curves, phase portrait, quasi-stiffness, Lyapunov exponents"}};
    out["warnings"].push_back("short trial: " + a.short_trial +
                              "; analysed per step (l, CoM, XcoM, MOS per foot contact); mean "
                              "curves, phase portrait, quasi-stiffness and Lyapunov exponents "
                              "are not available");
  }

  // Prosthetic-ankle curves over the kept strides (cycle time-normalised).
  const bool have_ankle = !a.pre.prosthesis_time_s.empty();
  if (have_ankle && !short_trial) {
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
  } else if (!have_ankle) {
    out["warnings"].push_back("no prosthesis log: no ankle curves, quasi-stiffness or phase portrait");
  }

  if (have_ankle && options.quasi_stiffness && !short_trial) {
    out["quasi_stiffness"] = options.quasi_stiffness(a.stance);
  } else {
    out["quasi_stiffness"] = {
        {"computed", false},
        {"reason", short_trial  ? "not available: " + a.short_trial
                   : have_ankle ? std::string("no quasi-stiffness estimator was given (AnalysisOptions)")
                                : std::string("no prosthesis log")}};
  }

  // The ankle's own stiffness over controlled dorsiflexion: what a human
  // ankle (a lab's able-bodied trial) or a passive foot shows, per stance.
  if (have_ankle) {
    std::vector<std::pair<double, double>> stances;
    std::string basis;
    if (short_trial) {
      for (const FootContact& c : FootContacts(a.events, static_cast<datasets::Side>(ps))) {
        stances.emplace_back(c.strike_s, c.toe_off_s);
      }
      basis = "every complete " + std::string(SideName(ps)) + " foot contact (short trial)";
    } else {
      for (const Stride& s : a.strides[ps]) {
        if (s.kept && std::isfinite(s.toe_off_s)) stances.emplace_back(s.start_s, s.toe_off_s);
      }
      basis = "the kept " + std::string(SideName(ps)) + " strides, foot strike to detected toe-off";
    }
    out["controlled_dorsiflexion"] = ControlledDorsiflexionJson(a.pre, stances, basis, ps);
  }

  // ---- STABILITY: the stability measures (gait/stability.h) append their
  // ---- com / mos / lyapunov fields here, from the same SessionAnalysis `a`;
  // ---- a short trial gets them from its steps.
  if (!options.stability) {
    out["stability"] = {{"computed", false}, {"reason", "skipped (AnalysisOptions::stability)"}};
    return out;
  }
  std::vector<double> strikes;
  std::string basis;
  if (short_trial) {
    strikes = a.events.foot_strike_s[ps];
    basis = "every detected " + std::string(SideName(ps)) + " foot strike";
  } else {
    for (const Stride& s : a.strides[ps]) {
      if (s.kept) strikes.push_back(s.start_s);
    }
    basis = "the kept " + std::string(SideName(ps)) + " strides' foot strikes";
  }
  const Steps steps = ComputeSteps(a, strikes);
  std::string side_notes[2];
  out["steps"] = StepsJson(steps, basis, &out["warnings"], side_notes);
  // Which XcoM_AP the margins (per cycle and per step) are made of.
  const auto ap_form = [&](json* o) {
    if (!o->contains("mos") || !(*o)["mos"].is_object()) return;
    json& m = (*o)["mos"];
    m["ap_form"] = XcomApFormName(a.xcom_ap_form);
    if (a.xcom_ap_form == XcomApForm::kTreadmill) {
      m["belt_speed_m_per_s"] = session.meta.speed_m_per_s;
      m["ap_form_note"] = "Hof's treadmill form: XcoM_AP = p + (v + v_belt) / ω₀, the belt speed "
                          "(session speed_m_per_s) added to the lab-frame CoM velocity";
    } else {
      m["ap_form_note"] = "the paper's eq. 6 in the lab frame: XcoM_AP = p + v / ω₀; a treadmill "
                          "MOS_AP in this form is not comparable with an overground one";
    }
  };
  if (short_trial) {
    AppendShortTrialStability(a, steps, side_notes, &out);
    ap_form(&out);
    return out;
  }
  StabilityOptions stability;
  stability.time_normalisation = options.lyapunov_time_normalisation;
  stability.dimension_sensitivity = options.lyapunov_dimension_sensitivity;
  AppendStability(a, &out, stability);
  ap_form(&out);
  // Say per side when a foot's margins are missing or thin, next to them.
  for (int side = 0; side < 2; ++side) {
    if (side_notes[side].empty() || !out["mos"].contains(SideName(side))) continue;
    out["mos"][SideName(side)]["note"] = side_notes[side];
  }
  // Fewer strides than one of the paper's windows: state it in so many words.
  const size_t window = WindowOptions{}.window_strides;
  json& ly = out["lyapunov"];
  const size_t ly_strides = ly.value("strides", static_cast<size_t>(0));
  if (ly_strides < window) {
    std::string how, why_not = ly.value("error", std::string());
    for (const char* d : kDirectionNames) {
      if (!ly.contains(d)) continue;
      if (why_not.empty()) why_not = ly[d].value("error", std::string());
      if (ly[d].contains("reduction") && !ly[d]["reduction"].get<std::string>().empty()) {
        how = ly[d]["reduction"].get<std::string>();
        break;
      }
    }
    std::string note = "fewer strides than " + std::to_string(window) + " were available: " +
                       std::to_string(ly_strides) + " consecutive kept " + SideName(ps) +
                       " strides; " +
                       (how.empty() ? "no Lyapunov exponents: " + why_not
                                    : how + " (windows reduced, never padded)");
    ly["note"] = note;
    out["warnings"].push_back("lyapunov: " + note);
  }
  return out;
}

}  // namespace ankletune::gait
