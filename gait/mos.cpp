// Margins of stability per cycle and per foot contact (see mos.h).
#include "gait/mos.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <limits>

#include "datasets/input_error.h"
#include "gait/signal.h"

namespace ankletune::gait {

using datasets::InputError;

namespace {

void CheckSizes(size_t n, std::initializer_list<const std::vector<double>*> series) {
  for (const auto* v : series) {
    if (v->size() != n) {
      throw InputError("margins of stability: a series has " + std::to_string(v->size()) +
                       " samples, the clock " + std::to_string(n));
    }
  }
}

// One interval's scan: eqs. 7-8 over its loaded samples.
struct Scan {
  size_t samples = 0, loaded = 0;
  size_t first = 0, first_loaded = 0;
  double ml_min = std::numeric_limits<double>::infinity();
  double ap_max = -1.0;
  double signed_raw = datasets::kNaN;  // CoP_ML − XcoM_ML at the first loaded sample
  double lateral = 0.0;                // mean CoP_ML − CoM_ML over loaded samples
};

Scan ScanInterval(const std::vector<double>& time_s, const std::vector<double>& cop_ml,
                  const std::vector<double>& cop_ap, const std::vector<double>& xml,
                  const std::vector<double>& xap, const std::vector<double>& com_ml,
                  double start_s, double end_s, bool end_inclusive) {
  Scan sc;
  const size_t n = time_s.size();
  // The strike's own sample opens the interval even when its grid time is
  // a rounding step before the event's stamp (signal.h kSameSampleFraction).
  const double tol = SameSampleTolerance_s(time_s);
  sc.first = FirstSampleAtOrAfter(time_s, start_s);
  for (size_t i = sc.first;
       i < n && (time_s[i] < end_s - tol || (end_inclusive && time_s[i] <= end_s + tol)); ++i) {
    ++sc.samples;
    const double ml = cop_ml[i] - xml[i];
    const double ap = cop_ap[i] - xap[i];
    const double lat = cop_ml[i] - com_ml[i];
    if (!std::isfinite(ml) || !std::isfinite(ap) || !std::isfinite(lat)) continue;
    if (sc.loaded == 0) {
      sc.signed_raw = ml;
      sc.first_loaded = i;
    }
    sc.ml_min = std::min(sc.ml_min, std::fabs(ml));
    sc.ap_max = std::max(sc.ap_max, std::fabs(ap));
    sc.lateral += lat;
    ++sc.loaded;
  }
  if (sc.loaded > 0) sc.lateral /= static_cast<double>(sc.loaded);
  return sc;
}

// σ_s: the foot's side of the CoM, from the median lateral offset.
double LateralSign(std::vector<double> lateral) {
  if (lateral.empty()) return 1.0;
  std::nth_element(lateral.begin(), lateral.begin() + static_cast<long>(lateral.size() / 2),
                   lateral.end());
  return lateral[lateral.size() / 2] >= 0.0 ? 1.0 : -1.0;
}

}  // namespace

SideMargins MarginsOfStability(const std::vector<double>& time_s,
                               const std::vector<double>& cop_ml_m,
                               const std::vector<double>& cop_ap_m,
                               const std::vector<double>& xcom_ml_m,
                               const std::vector<double>& xcom_ap_m,
                               const std::vector<double>& com_ml_m,
                               const std::vector<Stride>& strides) {
  CheckSizes(time_s.size(), {&cop_ml_m, &cop_ap_m, &xcom_ml_m, &xcom_ap_m, &com_ml_m});
  std::vector<std::pair<double, Scan>> cycles;
  SideMargins out;
  for (const Stride& s : strides) {
    if (!s.kept) continue;
    const Scan sc = ScanInterval(time_s, cop_ml_m, cop_ap_m, xcom_ml_m, xcom_ap_m, com_ml_m,
                                 s.start_s, s.end_s, false);
    if (sc.loaded == 0) {
      ++out.skipped;
      continue;
    }
    // A stance the CoP covers only in part (the foot shared a plate, or
    // stepped off it) would give a margin of part of a stance.
    if (std::isfinite(s.toe_off_s)) {
      const Scan stance = ScanInterval(time_s, cop_ml_m, cop_ap_m, xcom_ml_m, xcom_ap_m, com_ml_m,
                                       s.start_s, s.toe_off_s, true);
      if (stance.samples > 0 && static_cast<double>(stance.loaded) <
                                    kMinLoadedFraction * static_cast<double>(stance.samples)) {
        ++out.skipped;
        continue;
      }
    }
    cycles.emplace_back(s.start_s, sc);
  }
  std::vector<double> lateral;
  for (const auto& c : cycles) lateral.push_back(c.second.lateral);
  out.lateral_sign = LateralSign(lateral);
  for (const auto& [start_s, sc] : cycles) {
    out.cycle_start_s.push_back(start_s);
    out.ml_m.push_back(sc.ml_min);
    out.ap_m.push_back(sc.ap_max);
    out.ml_signed_m.push_back(out.lateral_sign * sc.signed_raw);
  }
  return out;
}

std::vector<StepMargin> MarginsPerStep(const std::vector<double>& time_s,
                                       const std::vector<double>& cop_ml_m,
                                       const std::vector<double>& cop_ap_m,
                                       const std::vector<double>& com_ml_m,
                                       const std::vector<double>& com_ap_m,
                                       const std::vector<double>& xcom_ml_m,
                                       const std::vector<double>& xcom_ap_m,
                                       const std::vector<FootContact>& contacts,
                                       double min_loaded_fraction) {
  CheckSizes(time_s.size(), {&cop_ml_m, &cop_ap_m, &com_ml_m, &com_ap_m, &xcom_ml_m, &xcom_ap_m});
  if (!(min_loaded_fraction > 0.0 && min_loaded_fraction <= 1.0)) {
    throw InputError("margins per step: min_loaded_fraction = " + std::to_string(min_loaded_fraction) +
                     ", expected in (0, 1]");
  }
  std::vector<StepMargin> out;
  std::vector<double> raw_signed(contacts.size(), datasets::kNaN);
  std::vector<double> lateral[2];
  for (size_t k = 0; k < contacts.size(); ++k) {
    const FootContact& c = contacts[k];
    StepMargin m;
    m.side = c.side;
    m.strike_s = c.strike_s;
    m.toe_off_s = c.toe_off_s;
    const Scan sc = ScanInterval(time_s, cop_ml_m, cop_ap_m, xcom_ml_m, xcom_ap_m, com_ml_m,
                                 c.strike_s, c.toe_off_s, true);
    m.samples = sc.samples;
    m.loaded_fraction =
        sc.samples ? static_cast<double>(sc.loaded) / static_cast<double>(sc.samples) : 0.0;
    if (sc.samples == 0) {
      m.skipped = "no samples between strike and toe-off (outside the record)";
    } else if (m.loaded_fraction < min_loaded_fraction) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "CoP present in %.0f %% of the contact's %zu samples (at least %.0f %% needed)",
                    100.0 * m.loaded_fraction, sc.samples, 100.0 * min_loaded_fraction);
      m.skipped = buf;
    } else {
      m.ml_m = sc.ml_min;
      m.ap_m = sc.ap_max;
      raw_signed[k] = sc.signed_raw;
      m.com_m = {com_ml_m[sc.first], com_ap_m[sc.first]};
      m.xcom_m = {xcom_ml_m[sc.first], xcom_ap_m[sc.first]};
      m.cop_m = {cop_ml_m[sc.first_loaded], cop_ap_m[sc.first_loaded]};
      lateral[static_cast<int>(c.side)].push_back(sc.lateral);
    }
    out.push_back(m);
  }
  const double sign[2] = {LateralSign(lateral[0]), LateralSign(lateral[1])};
  for (size_t k = 0; k < out.size(); ++k) {
    out[k].lateral_sign = sign[static_cast<int>(out[k].side)];
    if (out[k].skipped.empty()) out[k].ml_signed_m = out[k].lateral_sign * raw_signed[k];
  }
  return out;
}

}  // namespace ankletune::gait
