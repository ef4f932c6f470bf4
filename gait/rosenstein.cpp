#include "gait/rosenstein.h"

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <thread>

#include "datasets/input_error.h"
#include "gait/embedding.h"
#include "gait/statistics.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;

// The element-wise loops below are compiled twice, for AVX2 and for the
// x86-64 baseline, and picked at load time (GCC function multi-versioning).
// Element-wise only, no reordered sums: both versions give identical bits.
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
#define ANKLETUNE_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define ANKLETUNE_VECTOR_CLONES
#endif

// ln(v) for a positive normal double, ~1e-14 relative: exponent split plus
// the atanh series of the mantissa in [√½, √2). The divergence curve takes
// ~10⁷ logarithms per series; written with integer shifts, selects and no
// int→double conversion (the exponent is rebuilt as a double through the
// 2⁵² trick) the loop over a pair's distances vectorises with plain SSE2 and
// runs several times faster than libm's log.
inline double LnPositiveNormal(double v) {
  constexpr double kLn2 = 0.69314718055994530942;
  constexpr double kTwo52 = 4503599627370496.0;
  constexpr uint64_t kMantissa = 0x000FFFFFFFFFFFFFull;
  // Mantissa bits of √2: a mantissa at or above it is halved (exponent + 1)
  // so that m ∈ [√½, √2). `high` is the carry of mant + (2⁵² − that), 0 or 1.
  constexpr uint64_t kSqrt2Mantissa = 0x6A09E667F3BCDull;
  uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  const uint64_t mant = bits & kMantissa;
  const uint64_t high = (mant + ((kMantissa + 1) - kSqrt2Mantissa)) >> 52;
  // Biased exponent (+ high) as a double: (2⁵² + n) − 2⁵².
  const uint64_t e_bits = ((bits >> 52) + high) | 0x4330000000000000ull;
  double e;
  std::memcpy(&e, &e_bits, sizeof e);
  e -= kTwo52 + 1023.0;
  const uint64_t m_bits = mant | ((1023 - high) << 52);
  double m;
  std::memcpy(&m, &m_bits, sizeof m);
  const double s = (m - 1.0) / (m + 1.0);
  const double s2 = s * s;
  const double p =
      1.0 + s2 * (1.0 / 3 + s2 * (1.0 / 5 + s2 * (1.0 / 7 + s2 * (1.0 / 9 + s2 * (1.0 / 11 +
      s2 * (1.0 / 13 + s2 * (1.0 / 15 + s2 * (1.0 / 17))))))));
  return e * kLn2 + 2.0 * s * p;
}

ANKLETUNE_VECTOR_CLONES
double CountOutOfRange(const double* v, size_t n) {
  double acc[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    for (size_t l = 0; l < 8; ++l) {
      acc[l] += (v[i + l] >= DBL_MIN && v[i + l] <= DBL_MAX) ? 0.0 : 1.0;
    }
  }
  double out = 0.0;
  for (; i < n; ++i) out += (v[i] >= DBL_MIN && v[i] <= DBL_MAX) ? 0.0 : 1.0;
  for (double a : acc) out += a;
  return out;
}

ANKLETUNE_VECTOR_CLONES
void AddLogs(const double* v, size_t n, double* sum) {
  for (size_t i = 0; i < n; ++i) sum[i] += LnPositiveNormal(v[i]);
}

ANKLETUNE_VECTOR_CLONES
void AddRow(const double* v, size_t n, double* sum) {
  for (size_t i = 0; i < n; ++i) sum[i] += v[i];
}

ANKLETUNE_VECTOR_CLONES
void LogsInPlace(double* v, size_t n) {
  for (size_t i = 0; i < n; ++i) v[i] = LnPositiveNormal(v[i]);
}

// sq[t] = (xj[t] − xk[t])², t < len.
ANKLETUNE_VECTOR_CLONES
void SquaredDifferences(const double* xj, const double* xk, size_t len, double* sq) {
  for (size_t t = 0; t < len; ++t) {
    const double diff = xj[t] - xk[t];
    sq[t] = diff * diff;
  }
}

// One pair's squared distances d2[i] = Σ_m sq[i + mτ] (summed in m order,
// so the same bits as summing the d coordinates' squares one by one) and,
// in the same pass, next[i] = product[i] · d2[i] (d2[i] alone when product
// is null); returns how many d2[i] are zero or subnormal. kD > 0 fixes d
// at compile time so the shifted sum unrolls; kD = 0 takes it at run time.
// One fused pass instead of d passes over d2 plus a count and a multiply:
// this loop runs 10⁷ times per series.
template <size_t kD>
[[gnu::always_inline]] inline uint64_t RowKernel(const double* sq, size_t n, size_t d, size_t tau,
                                                 const double* product, double* next) {
  const size_t dim = kD > 0 ? kD : d;
  uint64_t tiny = 0;
  for (size_t i = 0; i < n; ++i) {
    double s = sq[i];
    for (size_t m = 1; m < dim; ++m) s += sq[i + m * tau];
    tiny += s < DBL_MIN ? 1 : 0;
    next[i] = product != nullptr ? product[i] * s : s;
  }
  return tiny;
}

ANKLETUNE_VECTOR_CLONES
uint64_t PairRow(const double* sq, size_t n, size_t d, size_t tau, const double* product,
                 double* next) {
  switch (d) {
    case 1: return RowKernel<1>(sq, n, d, tau, product, next);
    case 2: return RowKernel<2>(sq, n, d, tau, product, next);
    case 3: return RowKernel<3>(sq, n, d, tau, product, next);
    case 4: return RowKernel<4>(sq, n, d, tau, product, next);
    case 5: return RowKernel<5>(sq, n, d, tau, product, next);
    case 6: return RowKernel<6>(sq, n, d, tau, product, next);
    default: return RowKernel<0>(sq, n, d, tau, product, next);
  }
}

// Σ over neighbour pairs (j, k) of ln ‖s(j+i) − s(k+i)‖², per offset i.
// ln is the costly part, so the pairs are taken in blocks of kBlock and one
// logarithm of the running product of their squared distances replaces
// kBlock logarithms. The series is scaled to unit SD beforehand, so squared
// distances sit near 1 and a product of 8 stays far inside double range; an
// offset where it would not is recomputed pair by pair from the block's
// (j, k). A pair that touches a zero or subnormal distance is summed alone
// and counted per offset. Everything stays in L1: one product row, no block
// of rows.
class LogSum {
 public:
  static constexpr size_t kBlock = 8;
  LogSum(const std::vector<double>& z, size_t n, size_t dim, size_t delay)
      : z_(z), n_(n), dim_(dim), delay_(delay), sum_(n, 0.0), partial_(n, 0.0), product_(n),
        next_(n), sq_(n + (dim - 1) * delay) {}

  // Adds the pair (j, k): its squared distances at offsets 0 … n − 1 are
  // Σ_m (z(j + i + mτ) − z(k + i + mτ))².
  void Add(size_t j, size_t k) {
    SquaredDifferences(z_.data() + j, z_.data() + k, sq_.size(), sq_.data());
    const double* product = pending_ == 0 ? nullptr : product_.data();
    if (PairRow(sq_.data(), n_, dim_, delay_, product, next_.data()) != 0) {
      // Rare: recompute the row alone and sum its logs one by one.
      PairRow(sq_.data(), n_, dim_, delay_, nullptr, next_.data());
      for (size_t i = 0; i < n_; ++i) {
        if (next_[i] > 0.0) {
          sum_[i] += std::log(next_[i]);
          partial_[i] += 1.0;
        }
      }
      return;
    }
    product_.swap(next_);
    pairs_[pending_] = {j, k};
    if (++pending_ == kBlock) Flush();
  }

  // Adds the pairs (j_q, j_q + δ), q = 0 … count − 1, j_0 < j_1 < … all
  // within `cover` − n + 1 of j_0. Their squared distance at offset i is
  // D(j_q − j_0 + i), D(a) = ‖s(j_0 + a) − s(j_0 + δ + a)‖²: one row of
  // `cover` logarithms serves all of them, instead of one row of n per pair
  // (a series' pairs share few distinct δ, about a stride apart, so the
  // rows of one δ overlap heavily).
  void AddShifted(const size_t* j, size_t count, size_t k0, size_t cover) {
    run_sq_.resize(cover + (dim_ - 1) * delay_);
    run_.resize(cover);
    SquaredDifferences(z_.data() + j[0], z_.data() + k0, run_sq_.size(), run_sq_.data());
    if (PairRow(run_sq_.data(), cover, dim_, delay_, nullptr, run_.data()) != 0) {
      // A zero or subnormal distance somewhere: pair by pair (rare).
      for (size_t q = 0; q < count; ++q) Add(j[q], k0 + (j[q] - j[0]));
      return;
    }
    LogsInPlace(run_.data(), cover);
    for (size_t q = 0; q < count; ++q) AddRow(run_.data() + (j[q] - j[0]), n_, sum_.data());
    full_ += static_cast<double>(count);
  }

  void Flush() {
    if (pending_ == 0) return;
    if (CountOutOfRange(product_.data(), n_) == 0.0) {
      AddLogs(product_.data(), n_, sum_.data());
    } else {
      for (size_t i = 0; i < n_; ++i) {
        const double p = product_[i];
        if (p >= DBL_MIN && p <= DBL_MAX) {
          sum_[i] += LnPositiveNormal(p);
          continue;
        }
        for (size_t q = 0; q < pending_; ++q) {
          double d2 = 0.0;
          for (size_t m = 0; m < dim_; ++m) {
            const double diff = z_[pairs_[q][0] + i + m * delay_] - z_[pairs_[q][1] + i + m * delay_];
            d2 += diff * diff;
          }
          sum_[i] += LnPositiveNormal(d2);
        }
      }
    }
    full_ += static_cast<double>(pending_);
    pending_ = 0;
  }

  // Mean of ln d2 at offset i (after Flush); -inf if no pair contributed.
  double Mean(size_t i) const {
    const double count = full_ + partial_[i];
    return count > 0.0 ? sum_[i] / count : -std::numeric_limits<double>::infinity();
  }

 private:
  const std::vector<double>& z_;
  size_t n_, dim_, delay_;
  std::vector<double> sum_, partial_, product_, next_, sq_, run_sq_, run_;
  std::array<std::array<size_t, 2>, kBlock> pairs_{};
  size_t pending_ = 0;
  double full_ = 0.0;
};

void CheckSeries(const double* x, size_t n) {
  double lo = 0.0, hi = 0.0;
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(x[i])) {
      throw InputError("divergence: sample " + std::to_string(i) + " is not finite");
    }
    if (i == 0 || x[i] < lo) lo = x[i];
    if (i == 0 || x[i] > hi) hi = x[i];
  }
  if (!(hi > lo)) throw InputError("divergence: the series is constant");
}

// A shared row of logarithms (LogSum::AddShifted) costs about this many
// times a pair's row through the block products, per sample: used where
// the pairs' rows overlap more than that.
constexpr size_t kSharedRowCost = 3;

struct Sizes {
  size_t d, tau, m_track, exclusion, span, n_ref;
};

// Validates one series (or window) of n samples; the sizes it implies.
Sizes CheckInput(const double* x, size_t n, const DivergenceOptions& o) {
  CheckSeries(x, n);
  Sizes s;
  s.d = o.dim;
  s.tau = o.delay;
  s.m_track = o.tracked_samples();
  s.exclusion = o.exclusion();
  s.span = (s.d - 1) * s.tau;
  // Usable references need a neighbour outside the exclusion window on at
  // least one side, so the candidate set must exceed it.
  const size_t needed = s.span + s.m_track + s.exclusion + 2;
  if (n < needed) {
    throw InputError("divergence: series of " + std::to_string(n) +
                     " samples is too short: d = " + std::to_string(s.d) + ", τ = " +
                     std::to_string(s.tau) + ", tracking " + std::to_string(s.m_track) +
                     " samples and excluding ±" + std::to_string(s.exclusion) +
                     " need at least " + std::to_string(needed));
  }
  // The pair grouping packs indices into 32 bits (CurveFromNeighbours).
  if (n >= (size_t{1} << 31)) {
    throw InputError("divergence: series of " + std::to_string(n) +
                     " samples; at most 2147483647 are supported");
  }
  s.n_ref = n - s.span - s.m_track;
  return s;
}

// The curve of one series x[0 … n) from the neighbour k(j) of each of its
// reference points (kNoNeighbour: none, or at distance 0).
DivergenceCurve CurveFromNeighbours(const double* x, size_t n, const Sizes& s,
                                    const std::vector<size_t>& k, double samples_per_stride) {
  // Unit-SD copy: distances near 1 keep LogSum's block products in range;
  // ln ‖·‖ of the original series is ln ‖·‖ of the copy + ln SD.
  double mean = 0.0;
  for (size_t i = 0; i < n; ++i) mean += x[i];
  mean /= static_cast<double>(n);
  double ss = 0.0;
  for (size_t i = 0; i < n; ++i) ss += (x[i] - mean) * (x[i] - mean);
  const double sd = std::sqrt(ss / static_cast<double>(n));
  std::vector<double> z(n);
  for (size_t i = 0; i < n; ++i) z[i] = (x[i] - mean) / sd;

  LogSum log_sum(z, s.m_track + 1, s.d, s.tau);
  DivergenceCurve out;
  out.samples_per_stride = samples_per_stride;
  out.n_reference_points = s.n_ref;
  // The pairs grouped by δ = k − j (then by j); within a group, stretches
  // whose rows overlap enough share one row (LogSum::AddShifted), the rest
  // go pair by pair.
  // Key (δ + n_ref) · 2³² + j: one integer sort (n < 2³¹ is checked).
  std::vector<uint64_t> by_shift;
  by_shift.reserve(s.n_ref);
  for (size_t j = 0; j < s.n_ref; ++j) {
    if (k[j] != kNoNeighbour) by_shift.push_back(((k[j] + s.n_ref - j) << 32) | j);
  }
  std::sort(by_shift.begin(), by_shift.end());
  out.n_pairs = by_shift.size();
  const size_t n_offsets = s.m_track + 1;
  constexpr uint64_t kLow = 0xFFFFFFFFull;
  std::vector<size_t> js;
  for (size_t g = 0; g < by_shift.size();) {
    // One stretch: same δ, each j within one row of the previous.
    const uint64_t shift = by_shift[g] >> 32;
    js.assign(1, by_shift[g] & kLow);
    size_t h = g + 1;
    while (h < by_shift.size() && (by_shift[h] >> 32) == shift &&
           (by_shift[h] & kLow) - js.back() < n_offsets) {
      js.push_back(by_shift[h] & kLow);
      ++h;
    }
    const size_t cover = js.back() - js.front() + n_offsets;
    const size_t k0 = js.front() + shift - s.n_ref;
    if (cover * kSharedRowCost < js.size() * n_offsets) {
      log_sum.AddShifted(js.data(), js.size(), k0, cover);
    } else {
      // ‖s(j+i) − s(k+i)‖² = Σ_m (x(j+i+mτ) − x(k+i+mτ))²: one pass of
      // squared scalar differences, then one pass of d shifted sums.
      for (const size_t j : js) log_sum.Add(j, k0 + (j - js.front()));
    }
    g = h;
  }
  if (out.n_pairs == 0) throw InputError("divergence: no neighbour pair with distance > 0");
  out.mean_log_distance.resize(s.m_track + 1);
  log_sum.Flush();
  const double ln_sd = std::log(sd);
  // ln ‖·‖ = ½ ln ‖·‖²
  for (size_t i = 0; i <= s.m_track; ++i) out.mean_log_distance[i] = 0.5 * log_sum.Mean(i) + ln_sd;
  return out;
}

// Runs f(t) for t = 0 … n_threads − 1 on that many threads (inline for one).
template <class F>
void RunThreads(unsigned n_threads, const F& f) {
  if (n_threads <= 1) {
    f(0u);
    return;
  }
  std::vector<std::thread> workers;
  for (unsigned t = 0; t < n_threads; ++t) workers.emplace_back([&f, t] { f(t); });
  for (auto& w : workers) w.join();
}

}  // namespace

size_t DivergenceOptions::tracked_samples() const {
  return static_cast<size_t>(std::lround(tracked_strides * samples_per_stride));
}

size_t DivergenceOptions::exclusion() const {
  return exclusion_samples ? *exclusion_samples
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
  const Sizes s = CheckInput(x.data(), x.size(), options);
  // Neighbours in the series' own units: the pairs do not depend on its
  // scale, and overlapping windows of one trial then find exactly the same
  // pairs in a shared index (RosensteinDivergenceWindows).
  const Embedding e = DelayEmbed(x, s.d, s.tau);
  const NeighbourIndex index(e, s.n_ref);
  std::vector<size_t> k(s.n_ref, kNoNeighbour);
  size_t hint = kNoNeighbour;
  for (size_t j = 0; j < s.n_ref; ++j) {
    double r2 = 0.0;
    // Neighbouring trajectories stay neighbours: k(j − 1) + 1 is a good
    // first bound for k(j).
    const size_t found = index.Nearest(e.point(j), j, s.exclusion, &r2, hint);
    hint = found == kNoNeighbour ? kNoNeighbour : found + 1;
    if (found != kNoNeighbour && r2 > 0.0) k[j] = found;
  }
  return CurveFromNeighbours(x.data(), x.size(), s, k, options.samples_per_stride);
}

DivergenceCurve RosensteinDivergenceFromPairs(const std::vector<double>& x,
                                              const DivergenceOptions& options,
                                              const std::vector<size_t>& k) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("divergence: " + error);
  const Sizes s = CheckInput(x.data(), x.size(), options);
  if (k.size() != s.n_ref) {
    throw InputError("divergence: " + std::to_string(k.size()) + " neighbour pairs given for " +
                     std::to_string(s.n_ref) + " reference points");
  }
  return CurveFromNeighbours(x.data(), x.size(), s, k, options.samples_per_stride);
}

std::vector<WindowDivergence> RosensteinDivergenceWindows(const std::vector<double>& x,
                                                          const DivergenceOptions& options,
                                                          size_t window_samples,
                                                          size_t step_samples, size_t n_windows,
                                                          unsigned threads) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("divergence: " + error);
  if (n_windows == 0 || step_samples == 0 || threads == 0 ||
      (n_windows - 1) * step_samples + window_samples > x.size()) {
    throw InputError("divergence windows: " + std::to_string(n_windows) + " windows of " +
                     std::to_string(window_samples) + " samples, step " +
                     std::to_string(step_samples) + ", do not fit " +
                     std::to_string(x.size()) + " samples (threads " +
                     std::to_string(threads) + ")");
  }
  std::vector<WindowDivergence> out(n_windows);
  std::vector<Sizes> sizes(n_windows);
  bool all_valid = true;
  for (size_t w = 0; w < n_windows; ++w) {
    try {
      sizes[w] = CheckInput(x.data() + w * step_samples, window_samples, options);
    } catch (const InputError& e) {
      out[w].error = e.what();
      all_valid = false;
    }
  }
  const unsigned n_threads = static_cast<unsigned>(std::min<size_t>(threads, n_windows));
  // A hole or a flat stretch, or windows that do not overlap enough for one
  // index over their union to be theirs: the windows that can be analysed
  // are, one by one.
  if (!all_valid || step_samples > sizes.front().n_ref) {
    RunThreads(n_threads, [&](unsigned t) {
      for (size_t w = t; w < n_windows; w += n_threads) {
        if (!out[w].error.empty()) continue;
        const std::vector<double> segment(
            x.begin() + static_cast<long>(w * step_samples),
            x.begin() + static_cast<long>(w * step_samples + window_samples));
        try {
          out[w].curve = RosensteinDivergence(segment, options);
        } catch (const InputError& e) {
          out[w].error = e.what();
        }
      }
    });
    return out;
  }
  // Every window's reference points (and candidates) are the points
  // o_w … o_w + n_ref − 1 of one embedding of x, o_w = w · step. One index
  // over their union; for each point j, the nearest neighbour over the
  // union of the windows that contain j is the answer for every one of
  // them that also contains it (it is the nearest of a superset, and ties
  // go to the smaller index in both); the windows left over, on either
  // side, form two smaller runs searched the same way. A point needs about
  // two searches instead of one per window.
  const Sizes& s = sizes.front();
  const size_t n_ref = s.n_ref;
  const size_t last_start = (n_windows - 1) * step_samples;
  const Embedding e = DelayEmbed(x, s.d, s.tau);
  const NeighbourIndex index(e, last_start + n_ref);
  std::vector<std::vector<size_t>> k(n_windows, std::vector<size_t>(n_ref, kNoNeighbour));
  const size_t n_points = last_start + n_ref;
  RunThreads(n_threads, [&](unsigned t) {
    const size_t begin = n_points * t / n_threads, end = n_points * (t + 1) / n_threads;
    // Per window, the previous point's neighbour + 1: a good first bound.
    std::vector<size_t> hint(n_windows, kNoNeighbour);
    std::vector<std::pair<size_t, size_t>> runs;
    for (size_t j = begin; j < end; ++j) {
      // Windows whose reference range [w · step, w · step + n_ref) holds j.
      const size_t wa = j < n_ref ? 0 : (j - n_ref) / step_samples + 1;
      const size_t wb = std::min(n_windows - 1, j / step_samples);
      runs.assign(1, {wa, wb});
      while (!runs.empty()) {
        const auto [a, b] = runs.back();
        runs.pop_back();
        const size_t lo = a * step_samples, hi = b * step_samples + n_ref;
        double r2 = 0.0;
        const size_t found = index.NearestInRange(e.point(j), j, s.exclusion, lo, hi, &r2, hint[a]);
        if (found == kNoNeighbour) {
          for (size_t w = a; w <= b; ++w) hint[w] = kNoNeighbour;
          continue;  // none in the union, so none in any of its windows
        }
        // Windows of [a, b] that contain `found`.
        const size_t ka = std::max(a, found < n_ref ? 0 : (found - n_ref) / step_samples + 1);
        const size_t kb = std::min(b, found / step_samples);
        for (size_t w = ka; w <= kb; ++w) {
          if (r2 > 0.0) k[w][j - w * step_samples] = found - w * step_samples;
          hint[w] = found + 1;
        }
        if (ka > a) runs.emplace_back(a, ka - 1);
        if (kb < b) runs.emplace_back(kb + 1, b);
      }
    }
  });
  RunThreads(n_threads, [&](unsigned t) {
    for (size_t w = t; w < n_windows; w += n_threads) {
      try {
        out[w].curve = CurveFromNeighbours(x.data() + w * step_samples, window_samples, sizes[w],
                                           k[w], options.samples_per_stride);
      } catch (const InputError& err) {
        out[w].error = err.what();
      }
    }
  });
  return out;
}

double FitDivergenceSlope(const DivergenceCurve& curve, double from_strides,
                          double to_strides) {
  return FitDivergenceLine(curve, from_strides, to_strides).slope;
}

LineFit FitDivergenceLine(const DivergenceCurve& curve, double from_strides, double to_strides) {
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
  return LeastSquaresLine(t, y);
}

}  // namespace ankletune::gait
