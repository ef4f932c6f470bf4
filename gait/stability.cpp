#include "gait/stability.h"

#include <algorithm>
#include <cmath>
#include <exception>

#include <nlohmann/json.hpp>

#include "datasets/input_error.h"
#include "datasets/units.h"
#include "gait/com.h"
#include "gait/signal.h"
#include "gait/statistics.h"
#include "gait/stride_normalise.h"

namespace ankletune::gait {

using datasets::InputError;
using nlohmann::json;

bool StabilityOptions::IsValid(std::string* error) const {
  if (!lyapunov.IsValid(error) || !windows.IsValid(error)) return false;
  if (std::fabs(lyapunov.samples_per_stride - std::round(lyapunov.samples_per_stride)) > 0.0) {
    if (error) *error = "samples per stride must be a whole number";
    return false;
  }
  return true;
}

namespace {

std::vector<double> KeptStarts(const std::vector<Stride>& strides) {
  std::vector<double> t;
  for (const Stride& s : strides) {
    if (s.kept) t.push_back(s.start_s);
  }
  return t;
}

void ComputeMosPart(const SessionAnalysis& a, StabilityResult* r) {
  const PreprocessedSession& pre = a.pre;
  const datasets::Session& session = *pre.source;
  const int ps = static_cast<int>(session.meta.subject.prosthetic_side);
  const double dt_s = 1.0 / session.meta.marker_rate_hz;
  const ComTrack com = ComFromPelvis(
      pre.marker_time_s,
      PelvisMarkers([&](const char* role) { return pre.MarkerForRole(role); }), dt_s);
  r->heel_marker = ps == 0 ? "LHEE" : "RHEE";
  const datasets::MarkerTrajectory* heel = pre.MarkerForRole(r->heel_marker);
  if (heel == nullptr) {
    throw InputError("CoM: markers.csv has no prosthetic heel marker (role " + r->heel_marker + ")");
  }
  const PendulumLength l = PendulumLengthAtStrikes(com, *heel, KeptStarts(a.strides[ps]));
  r->l_m = l.l_m;
  r->l_strikes = l.n_strikes;

  if (!pre.has_force) {
    r->mos_error = "no force-mat data (cop.csv): margins of stability need the CoP";
    return;
  }
  const std::vector<double> xml = ExtrapolatedCom(com.position_m[0], com.velocity_m_per_s[0], l.l_m);
  const std::vector<double> xap = ExtrapolatedComAp(com.position_m[1], com.velocity_m_per_s[1], l.l_m,
                                                    a.xcom_ap_form, session.meta.speed_m_per_s);
  // The force mat was resampled to the marker rate; put the XcoM on its clock.
  const std::vector<double> xml_c = ResampleLinear(pre.marker_time_s, xml, pre.cop_time_s);
  const std::vector<double> xap_c = ResampleLinear(pre.marker_time_s, xap, pre.cop_time_s);
  const std::vector<double> com_ml_c = ResampleLinear(pre.marker_time_s, com.position_m[0], pre.cop_time_s);
  for (int side = 0; side < 2; ++side) {
    r->mos[static_cast<size_t>(side)] =
        MarginsOfStability(pre.cop_time_s, pre.cop[side].cop_ml_m, pre.cop[side].cop_ap_m, xml_c,
                           xap_c, com_ml_c, a.strides[side]);
  }
}

void ComputeLyapunovPart(const SessionAnalysis& a, const StabilityOptions& o, StabilityResult* r) {
  const datasets::Session& session = *a.pre.source;
  const int ps = static_cast<int>(session.meta.subject.prosthetic_side);
  const double rate = session.meta.marker_rate_hz;
  const ComTrack raw = ComFromPelvis(
      session.markers.time_s,
      PelvisMarkers([&](const char* role) { return session.MarkerForRole(role); }), 1.0 / rate);
  const FilterSpec& f = a.pre.parameters.com_for_lyapunov;
  const ComTrack com = FilteredCom(raw, f.order, f.cutoff_hz, rate);
  const std::vector<double> boundaries = LongestContiguousRun(a.strides[ps]);
  if (boundaries.size() < 2) throw InputError("no kept prosthetic-side strides for the Lyapunov exponents");
  r->lyapunov_strides = boundaries.size() - 1;
  const size_t sps = static_cast<size_t>(std::lround(o.lyapunov.samples_per_stride));
  for (size_t d = 0; d < 3; ++d) {
    try {
      const std::vector<double> x =
          o.time_normalisation == TimeNormalisation::kRun
              ? NormaliseRun(com.time_s, com.velocity_m_per_s[d], boundaries, sps)
              : NormaliseStrides(com.time_s, com.velocity_m_per_s[d], boundaries, sps);
      LyapunovOptions lo = o.lyapunov;
      if (o.delay_per_direction[d]) lo.delay = o.delay_per_direction[d];
      if (o.dim_per_direction[d]) lo.dim = o.dim_per_direction[d];
      r->lyapunov[d].result = ComputeWindowedLyapunov(x, r->lyapunov_strides, lo, o.windows);
      const WindowedLyapunov& w = *r->lyapunov[d].result;
      // The per-trial embedding is one τ and one d for every window: the
      // neighbours at d ± 1 are searched on those same windows.
      if (o.dimension_sensitivity && !o.windows.embedding_per_window && !w.windows.empty()) {
        DimensionSensitivity s;
        s.delay = w.windows.front().delay;
        const size_t dim = w.windows.front().dim;
        for (size_t k = dim > 1 ? dim - 1 : dim; k <= dim + 1; ++k) {
          s.dims.push_back(k);
          if (k == dim) {
            s.lambda_s.push_back(w.lambda_s.mean);
            s.lambda_l.push_back(w.lambda_l.mean);
            s.errors.emplace_back();
            continue;
          }
          LyapunovOptions fixed = lo;
          fixed.delay = s.delay;
          fixed.dim = k;
          try {
            const WindowedLyapunov wk = ComputeWindowedLyapunov(x, r->lyapunov_strides, fixed, o.windows);
            s.lambda_s.push_back(wk.lambda_s.mean);
            s.lambda_l.push_back(wk.lambda_l.mean);
            s.errors.emplace_back();
          } catch (const std::exception& e) {
            s.lambda_s.push_back(std::nan(""));
            s.lambda_l.push_back(std::nan(""));
            s.errors.emplace_back(e.what());
          }
        }
        r->lyapunov[d].sensitivity = s;
      }
    } catch (const std::exception& e) {
      r->lyapunov[d].error = e.what();
    }
  }
}

json MeanSdJson(const MeanSd& m) { return {{"mean", m.mean}, {"sd", m.sd}}; }

// NaN (an offset where a window had no pair) becomes null: JSON has no NaN.
json FiniteOrNull(const std::vector<double>& v) {
  json out = json::array();
  for (double x : v) {
    if (std::isfinite(x)) {
      out.push_back(x);
    } else {
      out.push_back(nullptr);
    }
  }
  return out;
}

json FitJson(const RangeFit& f) {
  return {{"from_strides", f.from_strides},
          {"to_strides", f.to_strides},
          {"slope", f.slope},
          {"intercept", f.intercept}};
}

json DivergenceJson(const DivergenceSummary& d) {
  return {{"time_strides", d.time_strides},
          {"mean_ln_distance", FiniteOrNull(d.mean_ln_distance)},
          {"sd_ln_distance", FiniteOrNull(d.sd_ln_distance)},
          {"short_fit", FitJson(d.short_fit)},
          {"long_fit", FitJson(d.long_fit)}};
}

json SensitivityJson(const DimensionSensitivity& s) {
  json j{{"delay", s.delay}, {"dims", s.dims}, {"lambda_s", FiniteOrNull(s.lambda_s)},
         {"lambda_l", FiniteOrNull(s.lambda_l)}, {"errors", s.errors}};
  // The chosen d is the middle entry (or the first when d = 1).
  const size_t at = s.dims.size() == 3 ? 1 : 0;
  for (const char* w : {"s", "l"}) {
    const std::vector<double>& v = w[0] == 's' ? s.lambda_s : s.lambda_l;
    double worst = std::nan("");
    for (size_t i = 0; i < v.size(); ++i) {
      if (i == at || !std::isfinite(v[i]) || !std::isfinite(v[at]) || v[at] == 0.0) continue;
      const double rel = std::fabs(v[i] - v[at]) / std::fabs(v[at]);
      worst = std::isfinite(worst) ? std::max(worst, rel) : rel;
    }
    j[std::string("max_relative_change_") + w] = std::isfinite(worst) ? json(worst) : json(nullptr);
  }
  return j;
}

}  // namespace

json MarginValuesJson(const std::vector<double>& values_m) {
  json out;
  std::vector<double> mm;
  for (double v : values_m) mm.push_back(datasets::units::MToMm(v));
  if (mm.empty()) {
    out["mean"] = nullptr;
    out["sd"] = nullptr;
  } else {
    const MeanSd m = ComputeMeanSd(mm, "margin of stability");
    out["mean"] = m.mean;
    out["sd"] = m.sd;
  }
  out["values"] = mm;
  return out;
}


StabilityResult ComputeStability(const SessionAnalysis& analysis, const StabilityOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("stability options: " + error);
  if (analysis.pre.source == nullptr) throw InputError("stability: the analysis has no session");
  StabilityResult r;
  try {
    ComputeMosPart(analysis, &r);
  } catch (const std::exception& e) {
    r.com_error = e.what();
  }
  if (options.compute_lyapunov) {
    try {
      ComputeLyapunovPart(analysis, options, &r);
    } catch (const std::exception& e) {
      r.lyapunov_error = e.what();
    }
  } else {
    r.lyapunov_error = "not computed (disabled)";
  }
  return r;
}

json StabilityJson(const StabilityResult& r, const StabilityOptions& options) {
  json out;
  json& com = out["com"];
  if (r.l_m) {
    com = {{"l_m", *r.l_m}, {"n_strikes", r.l_strikes}, {"heel_marker", r.heel_marker}};
  } else {
    com = {{"l_m", nullptr}, {"error", r.com_error}};
  }
  json& mos = out["mos"];
  if (!r.com_error.empty() || !r.mos_error.empty()) {
    mos["error"] = r.com_error.empty() ? r.mos_error : r.com_error;
  } else {
    for (int side = 0; side < 2; ++side) {
      const SideMargins& m = *r.mos[static_cast<size_t>(side)];
      json s;
      s["ml_mm"] = MarginValuesJson(m.ml_m);
      s["ap_mm"] = MarginValuesJson(m.ap_m);
      s["ml_signed_mm"] = MarginValuesJson(m.ml_signed_m);
      s["n_cycles"] = m.ml_m.size();
      s["skipped"] = m.skipped;
      s["lateral_sign"] = m.lateral_sign;
      mos[side == 0 ? "left" : "right"] = s;
    }
  }
  json& ly = out["lyapunov"];
  ly["samples_per_stride"] = options.lyapunov.samples_per_stride;
  ly["strides"] = r.lyapunov_strides;
  ly["time_normalisation"] = TimeNormalisationName(options.time_normalisation);
  if (!r.lyapunov_error.empty()) {
    ly["error"] = r.lyapunov_error;
    return out;
  }
  for (size_t d = 0; d < 3; ++d) {
    json& j = ly[kDirectionNames[d]];
    const DirectionLyapunov& dl = r.lyapunov[d];
    if (!dl.result) {
      j["error"] = dl.error;
      continue;
    }
    const WindowedLyapunov& w = *dl.result;
    j["delay"] = MeanSdJson(w.delay);
    j["dim"] = MeanSdJson(w.dim);
    j["lambda_s"] = MeanSdJson(w.lambda_s);
    j["lambda_l"] = MeanSdJson(w.lambda_l);
    j["windows"] = json::array();
    for (size_t i = 0; i < w.windows.size(); ++i) {
      const LyapunovResult& lr = w.windows[i];
      j["windows"].push_back({{"start_stride", w.window_start_stride[i]},
                              {"delay", lr.delay},
                              {"dim", lr.dim},
                              {"lambda_s", lr.lambda_s},
                              {"lambda_l", lr.lambda_l},
                              {"n_pairs", lr.n_pairs}});
    }
    j["divergence"] = DivergenceJson(w.divergence);
    j["n_windows"] = w.windows.size();
    j["window_strides"] = w.window_strides;
    j["reduction"] = w.reduction;
    j["skipped"] = w.skipped;
    if (dl.sensitivity) j["dimension_sensitivity"] = SensitivityJson(*dl.sensitivity);
  }
  ly["embedding_fixed"] = {{"delay", json::array()}, {"dim", json::array()}};
  for (size_t d = 0; d < 3; ++d) {
    ly["embedding_fixed"]["delay"].push_back(options.delay_per_direction[d] ? json(*options.delay_per_direction[d]) : json(nullptr));
    ly["embedding_fixed"]["dim"].push_back(options.dim_per_direction[d] ? json(*options.dim_per_direction[d]) : json(nullptr));
  }
  return out;
}

void AppendStability(const SessionAnalysis& analysis, json* analysis_json,
                     const StabilityOptions& options) {
  json s = StabilityJson(ComputeStability(analysis, options), options);
  for (auto it = s.begin(); it != s.end(); ++it) (*analysis_json)[it.key()] = it.value();
}

}  // namespace ankletune::gait
