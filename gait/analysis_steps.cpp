#include "gait/analysis_steps.h"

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

namespace ankletune::gait {

using analysis_json::Num;
using analysis_json::Nums;
using analysis_json::SideName;
using datasets::InputError;
using datasets::units::kDegPerRad;
using nlohmann::json;

namespace {

json Pair(const std::array<double, 2>& v_m) {
  return json::array({Num(datasets::units::MToMm(v_m[0])), Num(datasets::units::MToMm(v_m[1]))});
}

// Per side: how much of the foot's stance the CoP covers, and a sentence
// when margins are missing for some contacts (the Moore right belt: the
// recording's right CoP is not under the right foot, the import dropped it).
// `note` is set (for warnings and mos.<side>.note) only when fewer than half
// the contacts have margins: one contact cut by the record's end is no news.
json StepSideJson(const Steps& st, int side, std::string* note) {
  size_t samples = 0, loaded = 0, computed = 0;
  for (const StepMargin& m : st.margins) {
    if (static_cast<int>(m.side) != side) continue;
    samples += m.samples;
    loaded += static_cast<size_t>(std::lround(m.loaded_fraction * static_cast<double>(m.samples)));
    computed += m.skipped.empty() ? 1 : 0;
  }
  const size_t n = st.n_contacts[side];
  const double coverage = samples ? static_cast<double>(loaded) / static_cast<double>(samples) : 0.0;
  json j{{"n_contacts", n}, {"n_with_margins", computed},
         {"cop_stance_coverage", samples ? json(coverage) : json(nullptr)}};
  note->clear();
  if (n == 0) {
    *note = std::string(SideName(side)) + " foot: no complete contact (strike then toe-off) detected";
  } else if (computed < n) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "%s foot: the CoP covers %.0f %% of its stance samples; margins of stability "
                  "for %zu of %zu contacts (a contact needs %.0f %%)%s",
                  SideName(side), 100.0 * coverage, computed, n, 100.0 * kMinLoadedFraction,
                  computed == 0 ? std::string(": no " + std::string(SideName(side)) +
                                              "-side margins, the CoP is unusable or absent "
                                              "(see the import notes)").c_str()
                                : "");
    *note = buf;
  }
  if (!note->empty()) j["note"] = *note;
  if (2 * computed >= n) note->clear();
  return j;
}


}  // namespace

Steps ComputeSteps(const SessionAnalysis& a, const std::vector<double>& strikes_for_l) {
  Steps st;
  const PreprocessedSession& pre = a.pre;
  const datasets::Session& session = *pre.source;
  const int ps = static_cast<int>(session.meta.subject.prosthetic_side);
  ComTrack com;
  try {
    com = ComFromPelvis(pre.marker_time_s,
                        PelvisMarkers([&](const char* role) { return pre.MarkerForRole(role); }),
                        1.0 / session.meta.marker_rate_hz);
    st.heel_marker = ps == 0 ? "LHEE" : "RHEE";
    const datasets::MarkerTrajectory* heel = pre.MarkerForRole(st.heel_marker);
    if (heel == nullptr) {
      throw InputError("CoM: markers.csv has no prosthetic heel marker (role " + st.heel_marker + ")");
    }
    st.l = PendulumLengthAtStrikes(com, *heel, strikes_for_l);
  } catch (const std::exception& e) {
    st.com_error = e.what();
    return st;
  }
  if (!pre.has_force) {
    st.mos_error = "no force-mat data (cop.csv): margins of stability need the CoP";
    return st;
  }
  try {
    const std::vector<double>& tc = pre.cop_time_s;
    const auto on_cop = [&](const std::vector<double>& x) {
      return ResampleLinear(pre.marker_time_s, x, tc);
    };
    const std::vector<double> xml = on_cop(ExtrapolatedCom(com.position_m[0], com.velocity_m_per_s[0], st.l->l_m));
    const std::vector<double> xap = on_cop(ExtrapolatedComAp(com.position_m[1], com.velocity_m_per_s[1], st.l->l_m,
                                                             a.xcom_ap_form, session.meta.speed_m_per_s));
    const std::vector<double> cml = on_cop(com.position_m[0]);
    const std::vector<double> cap = on_cop(com.position_m[1]);
    for (int side = 0; side < 2; ++side) {
      const std::vector<FootContact> contacts =
          FootContacts(a.events, static_cast<datasets::Side>(side));
      st.n_contacts[side] = contacts.size();
      const std::vector<StepMargin> m = MarginsPerStep(
          tc, pre.cop[side].cop_ml_m, pre.cop[side].cop_ap_m, cml, cap, xml, xap, contacts);
      st.margins.insert(st.margins.end(), m.begin(), m.end());
    }
    std::sort(st.margins.begin(), st.margins.end(),
              [](const StepMargin& x, const StepMargin& y) { return x.strike_s < y.strike_s; });
  } catch (const std::exception& e) {
    st.mos_error = e.what();
    st.margins.clear();
  }
  return st;
}

json StepsJson(const Steps& st, const std::string& basis, json* warnings,
               std::string side_notes[2]) {
  json out;
  if (!st.com_error.empty()) return json{{"error", st.com_error}};
  out["l_m"] = st.l->l_m;
  out["l_basis"] = basis;
  if (!st.mos_error.empty()) {
    out["error"] = st.mos_error;
    return out;
  }
  json contacts = json::array();
  for (const StepMargin& m : st.margins) {
    json c{{"side", SideName(static_cast<int>(m.side))},
           {"strike_s", m.strike_s},
           {"toe_off_s", m.toe_off_s},
           {"cop_coverage", m.loaded_fraction}};
    if (m.skipped.empty()) {
      c["mos_ml_mm"] = datasets::units::MToMm(m.ml_m);
      c["mos_ap_mm"] = datasets::units::MToMm(m.ap_m);
      c["mos_ml_signed_mm"] = Num(datasets::units::MToMm(m.ml_signed_m));
      c["com_mm"] = Pair(m.com_m);
      c["xcom_mm"] = Pair(m.xcom_m);
      c["cop_mm"] = Pair(m.cop_m);
    } else {
      c["skipped"] = m.skipped;
    }
    contacts.push_back(c);
  }
  out["contacts"] = contacts;
  for (int side = 0; side < 2; ++side) {
    out[SideName(side)] = StepSideJson(st, side, &side_notes[side]);
    if (!side_notes[side].empty()) warnings->push_back(side_notes[side]);
  }
  return out;
}

// The stability fields of a short trial, from its steps (same schema as
// stability.h writes, plus a `basis` saying where the numbers come from).
void AppendShortTrialStability(const SessionAnalysis& a, const Steps& st,
                               const std::string side_notes[2], json* out) {
  const int ps = static_cast<int>(a.pre.source->meta.subject.prosthetic_side);
  json& com = (*out)["com"];
  if (st.l) {
    com = {{"l_m", st.l->l_m},
           {"n_strikes", st.l->n_strikes},
           {"heel_marker", st.heel_marker},
           {"basis", "every detected " + std::string(SideName(ps)) +
                         " (prosthetic) foot strike: too few kept strides"}};
  } else {
    com = {{"l_m", nullptr}, {"error", st.com_error}};
  }
  json& mos = (*out)["mos"];
  if (!st.com_error.empty() || !st.mos_error.empty()) {
    mos = {{"error", st.com_error.empty() ? st.mos_error : st.com_error}};
  } else {
    mos["basis"] = "per foot contact (strike to toe-off, mos.h MarginsPerStep): too few kept "
                   "strides for per-stride margins";
    for (int side = 0; side < 2; ++side) {
      std::vector<double> ml, ap, sg;
      size_t skipped = 0;
      double sign = 1.0;
      for (const StepMargin& m : st.margins) {
        if (static_cast<int>(m.side) != side) continue;
        if (!m.skipped.empty()) {
          ++skipped;
          continue;
        }
        ml.push_back(m.ml_m);
        ap.push_back(m.ap_m);
        sg.push_back(m.ml_signed_m);
        sign = m.lateral_sign;
      }
      json j{{"ml_mm", MarginValuesJson(ml)}, {"ap_mm", MarginValuesJson(ap)}, {"ml_signed_mm", MarginValuesJson(sg)},
             {"n_cycles", ml.size()}, {"skipped", skipped}, {"lateral_sign", sign}};
      if (!side_notes[side].empty()) j["note"] = side_notes[side];
      mos[SideName(side)] = j;
    }
  }
  json& ly = (*out)["lyapunov"];
  ly = {{"strides", a.report[ps].kept},
        {"error", "not available: " + a.short_trial +
                      " (Lyapunov exponents need a run of consecutive strides)"}};
}

}  // namespace ankletune::gait
