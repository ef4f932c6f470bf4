// Moving average, linear resampling, first differences (see signal.h).
#include "gait/signal.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ankletune::gait {

std::vector<double> MovingAverage(const std::vector<double>& x, size_t window) {
  if (window == 0) throw std::invalid_argument("MovingAverage: window must be >= 1");
  const size_t before = window / 2;
  const size_t after = window - 1 - before;
  const size_t n = x.size();
  std::vector<double> y(n);
  // Prefix sums of values and of NaN counts keep this O(n).
  std::vector<double> sum(n + 1, 0.0);
  std::vector<size_t> nans(n + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    const bool bad = !std::isfinite(x[i]);
    sum[i + 1] = sum[i] + (bad ? 0.0 : x[i]);
    nans[i + 1] = nans[i] + (bad ? 1 : 0);
  }
  for (size_t i = 0; i < n; ++i) {
    const size_t lo = i >= before ? i - before : 0;
    const size_t hi = std::min(n, i + after + 1);
    y[i] = nans[hi] - nans[lo] > 0 ? std::nan("")
                                   : (sum[hi] - sum[lo]) / static_cast<double>(hi - lo);
  }
  return y;
}

std::vector<double> ResampleLinear(const std::vector<double>& t_in,
                                   const std::vector<double>& x_in,
                                   const std::vector<double>& t_out) {
  if (t_in.size() != x_in.size()) {
    std::ostringstream m;
    m << "ResampleLinear: " << t_in.size() << " times but " << x_in.size() << " values";
    throw std::invalid_argument(m.str());
  }
  std::vector<double> y(t_out.size(), std::nan(""));
  const size_t n = t_in.size();
  if (n < 2) return y;
  const double front_tol = kSameSampleFraction * (t_in[1] - t_in[0]);
  const double back_tol = kSameSampleFraction * (t_in[n - 1] - t_in[n - 2]);
  size_t j = 0;
  for (size_t i = 0; i < t_out.size(); ++i) {
    const double t = t_out[i];
    if (!(t >= t_in.front() - front_tol && t <= t_in.back() + back_tol)) continue;
    // t_out is usually increasing: advance from the last interval, restart if not.
    if (t < t_in[j]) j = 0;
    while (j + 2 < n && t_in[j + 1] < t) ++j;
    const double t0 = t_in[j], t1 = t_in[j + 1];
    const double tol = kSameSampleFraction * (t1 - t0);
    const double u = (t - t0) / (t1 - t0);
    if (t - t0 <= tol) {
      y[i] = x_in[j];
    } else if (t1 - t <= tol) {
      y[i] = x_in[j + 1];
    } else {
      y[i] = x_in[j] + u * (x_in[j + 1] - x_in[j]);
    }
  }
  return y;
}

std::vector<double> FirstDifference(const std::vector<double>& x, double dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("FirstDifference: dt_s must be > 0");
  std::vector<double> d(x.size(), 0.0);
  if (x.size() < 2) return d;
  for (size_t i = 0; i + 1 < x.size(); ++i) d[i] = (x[i + 1] - x[i]) / dt_s;
  d.back() = d[d.size() - 2];
  return d;
}

double SameSampleTolerance_s(const std::vector<double>& t) {
  return t.size() < 2 ? 0.0 : kSameSampleFraction * (t[1] - t[0]);
}

size_t FirstSampleAtOrAfter(const std::vector<double>& t, double at_s) {
  const auto it = std::lower_bound(t.begin(), t.end(), at_s - SameSampleTolerance_s(t));
  return static_cast<size_t>(it - t.begin());
}

size_t FirstSampleAfter(const std::vector<double>& t, double at_s) {
  const auto it = std::upper_bound(t.begin(), t.end(), at_s + SameSampleTolerance_s(t));
  return static_cast<size_t>(it - t.begin());
}

std::vector<double> UniformTime(double t0_s, double t1_s, double rate_hz) {
  std::vector<double> t;
  if (!(rate_hz > 0.0) || !(t1_s >= t0_s)) return t;
  const auto n = static_cast<size_t>(std::floor((t1_s - t0_s) * rate_hz + kSameSampleFraction)) + 1;
  const double k0 = std::round(t0_s * rate_hz);
  const bool on_grid = std::fabs(t0_s * rate_hz - k0) <= kSameSampleFraction;
  t.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    t.push_back(on_grid ? (k0 + static_cast<double>(i)) / rate_hz
                        : t0_s + static_cast<double>(i) / rate_hz);
  }
  return t;
}

}  // namespace ankletune::gait
