#include "gait/rosenstein.h"

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "datasets/input_error.h"
#include "gait/embedding.h"
#include "gait/statistics.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;

// ln(v) for a positive normal double, ~1e-14 relative: exponent split plus
// the atanh series of the mantissa in [√½, √2). The divergence curve takes
// ~10⁷ logarithms per series; this form has no branches the compiler cannot
// turn into selects, which keeps the inner loop several times faster than
// libm's log while staying far below the noise of the estimate.
inline double LnPositiveNormal(double v) {
  constexpr double kLn2 = 0.69314718055994530942;
  constexpr double kSqrt2 = 1.41421356237309504880;
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  double e = static_cast<double>(static_cast<int64_t>(bits >> 52) - 1023);
  bits = (bits & 0x000FFFFFFFFFFFFFull) | 0x3FF0000000000000ull;
  double m;
  std::memcpy(&m, &bits, sizeof m);
  const bool high = m > kSqrt2;
  m = high ? 0.5 * m : m;
  e = high ? e + 1.0 : e;
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  const double p =
      1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 +
      s2 * (1.0 / 13 + s2 * (1.0 / 15 + s2 * (1.0 / 17))))))));
  return e * kLn2 + 2.0 * s * p;
}

void CheckSeries(const std::vector<double>& x) {
  double lo = 0.0, hi = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw InputError("divergence: sample " + std::to_string(i) + " is not finite");
    }
    if (i == 0 || x[i] < lo) lo = x[i];
    if (i == 0 || x[i] > hi) hi = x[i];
  }
  if (!(hi > lo)) throw InputError("divergence: the series is constant");
}

}  // namespace

size_t DivergenceOptions::tracked_samples() const {
  return static_cast<size_t>(std::lround(tracked_strides * samples_per_stride));
}

size_t DivergenceOptions::exclusion() const {
  return exclusion_samples != 0 ? exclusion_samples
                                : static_cast<size_t>(std::lround(samples_per_stride));
}

bool DivergenceOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (dim < 1 || dim > 30) return fail("embedding dimension " + std::to_string(dim) + " outside [1, 30]");
  if (delay < 1) return fail("delay must be ≥ 1 sample");
  if (!(samples_per_stride >= 2.0)) {
    return fail("samples per stride " + std::to_string(samples_per_stride) + " must be ≥ 2");
  }
  if (!(tracked_strides > 0.0) || tracked_samples() < 2) {
    return fail("tracked strides " + std::to_string(tracked_strides) + " must cover ≥ 2 samples");
  }
  return true;
}

DivergenceCurve RosensteinDivergence(const std::vector<double>& x,
                                     const DivergenceOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("divergence: " + error);
  CheckSeries(x);
  const size_t d = options.dim, tau = options.delay;
  const size_t m_track = options.tracked_samples();
  const size_t exclusion = options.exclusion();
  const size_t span = (d - 1) * tau;
  // Usable references need a neighbour outside the exclusion window on at
  // least one side, so the candidate set must exceed it.
  const size_t needed = span + m_track + exclusion + 2;
  if (x.size() < needed) {
    throw InputError("divergence: series of " + std::to_string(x.size()) +
                     " samples is too short: d = " + std::to_string(d) + ", τ = " +
                     std::to_string(tau) + ", tracking " + std::to_string(m_track) +
                     " samples and excluding ±" + std::to_string(exclusion) +
                     " need at least " + std::to_string(needed));
  }
  const Embedding e = DelayEmbed(x, d, tau);
  const size_t n_ref = e.n_points - m_track;
  const NeighbourIndex index(e, n_ref);

  std::vector<double> sum(m_track + 1, 0.0);
  std::vector<double> count(m_track + 1, 0.0);
  std::vector<double> sq(m_track + 1 + span);
  std::vector<double> d2(m_track + 1);
  DivergenceCurve out;
  out.samples_per_stride = options.samples_per_stride;
  out.n_reference_points = n_ref;
  for (size_t j = 0; j < n_ref; ++j) {
    double r2 = 0.0;
    const size_t k = index.Nearest(e.point(j), j, exclusion, &r2);
    if (k == kNoNeighbour || !(r2 > 0.0)) continue;
    ++out.n_pairs;
    // ‖s(j+i) − s(k+i)‖² = Σ_m (x(j+i+mτ) − x(k+i+mτ))²: one pass of squared
    // scalar differences, then d shifted sums.
    const double* xj = x.data() + j;
    const double* xk = x.data() + k;
    for (size_t t = 0; t < sq.size(); ++t) {
      const double diff = xj[t] - xk[t];
      sq[t] = diff * diff;
    }
    for (size_t i = 0; i <= m_track; ++i) d2[i] = sq[i];
    for (size_t m = 1; m < d; ++m) {
      const double* shifted = sq.data() + m * tau;
      for (size_t i = 0; i <= m_track; ++i) d2[i] += shifted[i];
    }
    for (size_t i = 0; i <= m_track; ++i) {
      const double v = d2[i];
      if (v >= DBL_MIN) {
        sum[i] += LnPositiveNormal(v);
        count[i] += 1.0;
      } else if (v > 0.0) {
        sum[i] += std::log(v);
        count[i] += 1.0;
      }
    }
  }
  if (out.n_pairs == 0) throw InputError("divergence: no neighbour pair with distance > 0");
  out.mean_log_distance.resize(m_track + 1);
  for (size_t i = 0; i <= m_track; ++i) {
    // ln ‖·‖ = ½ ln ‖·‖²
    out.mean_log_distance[i] = count[i] > 0.0 ? 0.5 * sum[i] / count[i]
                                              : -std::numeric_limits<double>::infinity();
  }
  return out;
}

double FitDivergenceSlope(const DivergenceCurve& curve, double from_strides,
                          double to_strides) {
  const double sps = curve.samples_per_stride;
  if (!(to_strides > from_strides) || from_strides < 0.0) {
    throw InputError("fit range " + std::to_string(from_strides) + ":" +
                     std::to_string(to_strides) + " strides must satisfy 0 ≤ from < to");
  }
  const long first = std::lround(from_strides * sps);
  const long last = std::lround(to_strides * sps);
  const long size = static_cast<long>(curve.mean_log_distance.size());
  if (last >= size) {
    throw InputError("fit range up to " + std::to_string(to_strides) +
                     " strides needs " + std::to_string(last + 1) +
                     " curve samples; the curve tracks " + std::to_string(size) +
                     " (track more strides)");
  }
  std::vector<double> t, y;
  for (long i = first; i <= last; ++i) {
    const double v = curve.mean_log_distance[static_cast<size_t>(i)];
    if (!std::isfinite(v)) {
      throw InputError("divergence curve is not finite at sample " + std::to_string(i));
    }
    t.push_back(static_cast<double>(i) / sps);
    y.push_back(v);
  }
  return LeastSquaresSlope(t, y);
}

}  // namespace ankletune::gait
