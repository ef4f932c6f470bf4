// Stride segmentation, sanity checks and time normalisation (see cycles.h).
#include "gait/cycles.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "datasets/input_error.h"
#include "gait/signal.h"

namespace ankletune::gait {
namespace {

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

double MedianOf(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t mid = v.size() / 2;
  return v.size() % 2 ? v[mid] : 0.5 * (v[mid - 1] + v[mid]);
}

}  // namespace

bool StrideOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  if (keep < 1) m << "keep = 0, expected >= 1";
  else if (!(min_stride_s > 0.0 && max_stride_s > min_stride_s))
    m << "stride time range [" << min_stride_s << ", " << max_stride_s
      << "] s; expected 0 < min < max";
  else if (!(max_relative_deviation > 0.0))
    m << "max_relative_deviation = " << max_relative_deviation << ", expected > 0";
  else if (!(stance_fraction > 0.0 && stance_fraction < 1.0))
    m << "stance_fraction = " << stance_fraction << ", expected in (0, 1)";
  if (m.str().empty()) return true;
  if (error) *error = m.str();
  return false;
}

std::vector<Stride> SegmentStrides(const GaitEvents& events, datasets::Side side,
                                   const StrideOptions& o) {
  std::string why;
  if (!o.IsValid(&why)) throw datasets::InputError("stride options: " + why);
  const int s = static_cast<int>(side);
  const std::vector<double>& strikes = events.foot_strike_s[s];
  const std::vector<double>& contra = events.foot_strike_s[1 - s];
  const std::vector<double>& toe_offs = events.toe_off_s[s];
  std::vector<Stride> out;
  if (strikes.size() < 2) return out;
  std::vector<double> durations;
  for (size_t i = 0; i + 1 < strikes.size(); ++i) durations.push_back(strikes[i + 1] - strikes[i]);
  const double median = MedianOf(durations);

  for (size_t i = 0; i + 1 < strikes.size(); ++i) {
    Stride st;
    st.side = side;
    st.start_s = strikes[i];
    st.end_s = strikes[i + 1];
    auto to = std::upper_bound(toe_offs.begin(), toe_offs.end(), st.start_s);
    if (to != toe_offs.end() && *to < st.end_s) st.toe_off_s = *to;
    const double d = st.duration_s();
    std::string& r = st.exclusion_reason;
    if (d < o.min_stride_s || d > o.max_stride_s) {
      r = "stride time " + Fixed(d, 3) + " s outside [" + Fixed(o.min_stride_s, 2) + ", " +
          Fixed(o.max_stride_s, 2) + "] s";
    } else if (std::abs(d - median) > o.max_relative_deviation * median) {
      r = "stride time " + Fixed(d, 3) + " s deviates " +
          Fixed(100.0 * std::abs(d - median) / median, 0) + " % from the median " +
          Fixed(median, 3) + " s (limit " + Fixed(100.0 * o.max_relative_deviation, 0) + " %)";
    } else if (o.require_alternation && !contra.empty()) {
      const auto lo = std::upper_bound(contra.begin(), contra.end(), st.start_s);
      const auto hi = std::lower_bound(contra.begin(), contra.end(), st.end_s);
      const long count = std::max(0L, static_cast<long>(hi - lo));
      if (count != 1) {
        r = std::to_string(count) + " contralateral foot strikes inside (expected 1: L/R must alternate)";
      }
    }
    if (r.empty() && o.require_toe_off && std::isnan(st.toe_off_s)) {
      r = "no toe-off detected inside the stride";
    }
    if (r.empty()) {
      for (const auto& [g0, g1] : o.gap_intervals_s) {
        if (g1 >= st.start_s && g0 <= st.end_s) {
          r = "touches an unfilled marker gap at " + Fixed(g0, 2) + "-" + Fixed(g1, 2) + " s";
          break;
        }
      }
    }
    out.push_back(st);
  }

  // Transients: the first strides go whatever their quality.
  const size_t drop = DropFirstFor(out.size(), o);
  for (size_t i = 0; i < out.size() && i < drop; ++i) {
    if (out[i].exclusion_reason.empty()) {
      out[i].exclusion_reason = "among the first " + std::to_string(drop) + " strides (transients)";
    }
  }
  size_t kept = 0;
  for (Stride& st : out) {
    if (!st.exclusion_reason.empty()) continue;
    if (kept < o.keep) {
      st.kept = true;
      ++kept;
    } else {
      st.exclusion_reason = "beyond the " + std::to_string(o.keep) + " strides asked";
    }
  }
  return out;
}

size_t DropFirstFor(size_t detected, const StrideOptions& options) {
  if (!options.drop_first_auto) return options.drop_first;
  const size_t spare = detected > options.keep ? detected - options.keep : 0;
  return std::min(options.drop_first, spare);
}

StrideReport Summarise(const std::vector<Stride>& strides, const StrideOptions& options) {
  StrideReport r;
  r.total = strides.size();
  r.asked = options.keep;
  r.dropped_first = DropFirstFor(r.total, options);
  for (const Stride& s : strides) r.kept += s.kept ? 1 : 0;
  if (r.kept < r.asked) {
    r.reduction = std::to_string(r.kept) + " strides kept, " + std::to_string(r.asked) + " asked (" +
                  std::to_string(r.total) + " detected, first " +
                  std::to_string(r.dropped_first) + " dropped)";
  }
  if (options.drop_first_auto && r.dropped_first < options.drop_first) {
    r.drop_note = "drop-first auto: " + std::to_string(r.dropped_first) + " of " +
                  std::to_string(r.total) + " detected strides dropped as transients, not " +
                  std::to_string(options.drop_first) + " (those need " +
                  std::to_string(options.drop_first + options.keep) + " detected strides to leave " +
                  std::to_string(options.keep) + ")";
  }
  return r;
}

std::vector<FootContact> FootContacts(const GaitEvents& events, datasets::Side side) {
  const int s = static_cast<int>(side);
  const std::vector<double>& strikes = events.foot_strike_s[s];
  const std::vector<double>& toe_offs = events.toe_off_s[s];
  std::vector<FootContact> out;
  for (size_t i = 0; i < strikes.size(); ++i) {
    const auto to = std::upper_bound(toe_offs.begin(), toe_offs.end(), strikes[i]);
    if (to == toe_offs.end()) continue;
    if (i + 1 < strikes.size() && *to >= strikes[i + 1]) continue;
    out.push_back(FootContact{side, strikes[i], *to});
  }
  return out;
}

std::vector<double> NormaliseCycle(const std::vector<double>& t, const std::vector<double>& x,
                                   double start_s, double end_s, size_t n_points) {
  std::vector<double> y(n_points, std::nan(""));
  if (t.size() < 2 || t.size() != x.size() || n_points < 2) return y;
  // A point within the tolerance of a stamp is that sample: an end event
  // computed a rounding step past the last stamp (7.24 + 1.8 =
  // 9.040000000000001 against 9.04) neither falls off the record nor mixes
  // in the neighbour beyond it.
  const double tol = SameSampleTolerance_s(t);
  auto it = std::upper_bound(t.begin(), t.end(), start_s);
  size_t j = it == t.begin() ? 0 : static_cast<size_t>(it - t.begin()) - 1;
  for (size_t p = 0; p < n_points; ++p) {
    const double tp = start_s + (end_s - start_s) * static_cast<double>(p) /
                                    static_cast<double>(n_points - 1);
    if (tp < t.front() - tol || tp > t.back() + tol) continue;
    while (j + 2 < t.size() && t[j + 1] < tp - tol) ++j;
    if (std::fabs(tp - t[j]) <= tol) {
      y[p] = x[j];
    } else if (std::fabs(tp - t[j + 1]) <= tol) {
      y[p] = x[j + 1];
    } else {
      const double u = (tp - t[j]) / (t[j + 1] - t[j]);
      y[p] = u <= 0.0 ? x[j] : (u >= 1.0 ? x[j + 1] : x[j] + u * (x[j + 1] - x[j]));
    }
  }
  return y;
}

MeanCurve MeanAcross(const std::vector<std::vector<double>>& cycles) {
  MeanCurve m;
  m.n = cycles.size();
  if (cycles.empty()) return m;
  const size_t n = cycles.front().size();
  m.mean.assign(n, std::nan(""));
  m.sd.assign(n, std::nan(""));
  for (size_t p = 0; p < n; ++p) {
    double sum = 0.0, sum2 = 0.0;
    size_t count = 0;
    for (const auto& c : cycles) {
      if (p < c.size() && std::isfinite(c[p])) {
        sum += c[p];
        ++count;
      }
    }
    if (count == 0) continue;
    const double mean = sum / static_cast<double>(count);
    for (const auto& c : cycles) {
      if (p < c.size() && std::isfinite(c[p])) sum2 += (c[p] - mean) * (c[p] - mean);
    }
    m.mean[p] = mean;
    m.sd[p] = count > 1 ? std::sqrt(sum2 / static_cast<double>(count - 1)) : 0.0;
  }
  return m;
}

}  // namespace ankletune::gait
