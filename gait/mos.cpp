#include "gait/mos.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "datasets/input_error.h"

namespace ankletune::gait {

using datasets::InputError;

SideMargins MarginsOfStability(const std::vector<double>& time_s,
                               const std::vector<double>& cop_ml_m,
                               const std::vector<double>& cop_ap_m,
                               const std::vector<double>& xcom_ml_m,
                               const std::vector<double>& xcom_ap_m,
                               const std::vector<double>& com_ml_m,
                               const std::vector<Stride>& strides) {
  const size_t n = time_s.size();
  for (const auto* v : {&cop_ml_m, &cop_ap_m, &xcom_ml_m, &xcom_ap_m, &com_ml_m}) {
    if (v->size() != n) {
      throw InputError("margins of stability: a series has " + std::to_string(v->size()) +
                       " samples, the clock " + std::to_string(n));
    }
  }
  struct Cycle {
    double start_s;
    double ml_min, ap_max, signed_raw, lateral;
  };
  std::vector<Cycle> cycles;
  SideMargins out;
  for (const Stride& s : strides) {
    if (!s.kept) continue;
    const auto first = std::lower_bound(time_s.begin(), time_s.end(), s.start_s);
    Cycle c{s.start_s, std::numeric_limits<double>::infinity(), -1.0, datasets::kNaN, 0.0};
    size_t loaded = 0;
    for (size_t i = static_cast<size_t>(first - time_s.begin()); i < n && time_s[i] < s.end_s; ++i) {
      const double ml = cop_ml_m[i] - xcom_ml_m[i];
      const double ap = cop_ap_m[i] - xcom_ap_m[i];
      const double lat = cop_ml_m[i] - com_ml_m[i];
      if (!std::isfinite(ml) || !std::isfinite(ap) || !std::isfinite(lat)) continue;
      if (loaded == 0) c.signed_raw = ml;
      c.ml_min = std::min(c.ml_min, std::fabs(ml));
      c.ap_max = std::max(c.ap_max, std::fabs(ap));
      c.lateral += lat;
      ++loaded;
    }
    if (loaded == 0) {
      ++out.skipped;
      continue;
    }
    c.lateral /= static_cast<double>(loaded);
    cycles.push_back(c);
  }
  if (!cycles.empty()) {
    std::vector<double> lateral;
    for (const Cycle& c : cycles) lateral.push_back(c.lateral);
    std::nth_element(lateral.begin(), lateral.begin() + static_cast<long>(lateral.size() / 2),
                     lateral.end());
    out.lateral_sign = lateral[lateral.size() / 2] >= 0.0 ? 1.0 : -1.0;
  }
  for (const Cycle& c : cycles) {
    out.cycle_start_s.push_back(c.start_s);
    out.ml_m.push_back(c.ml_min);
    out.ap_m.push_back(c.ap_max);
    out.ml_signed_m.push_back(out.lateral_sign * c.signed_raw);
  }
  return out;
}

}  // namespace ankletune::gait
