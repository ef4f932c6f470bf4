#include "gait/ranksum.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>
#include <utility>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

using datasets::InputError;

void CheckSample(const std::vector<double>& v, const char* name) {
  if (v.empty()) throw InputError(std::string("rank-sum: sample ") + name + " is empty");
  for (size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      throw InputError(std::string("rank-sum: sample ") + name + " value " +
                       std::to_string(i) + " is not finite");
    }
  }
}

// Doubled mid-ranks (integers, so the exact distribution can be counted over
// integer sums) of the pooled data, and Σ(t³ − t) over the tie groups.
std::vector<long> DoubledMidRanks(const std::vector<double>& pooled, double* tie_sum) {
  std::vector<size_t> order(pooled.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return pooled[a] < pooled[b]; });
  std::vector<long> ranks2(pooled.size());
  *tie_sum = 0.0;
  size_t i = 0;
  while (i < order.size()) {
    size_t j = i;
    while (j + 1 < order.size() && pooled[order[j + 1]] == pooled[order[i]]) ++j;
    // Ranks i+1 .. j+1 share their mean; doubled: (i + 1) + (j + 1).
    const long r2 = static_cast<long>(i + j + 2);
    for (size_t k = i; k <= j; ++k) ranks2[order[k]] = r2;
    const double t = static_cast<double>(j - i + 1);
    *tie_sum += t * t * t - t;
    i = j + 1;
  }
  return ranks2;
}

// P(W' ≤ w2) and P(W' ≥ w2) for doubled rank sums of subsets of size k,
// by counting subsets per sum (dynamic programming over the pooled ranks).
std::pair<double, double> ExactTails(const std::vector<long>& ranks2, size_t k, long w2) {
  const long max_sum = std::accumulate(ranks2.begin(), ranks2.end(), 0L);
  // ways[c][s]: number of subsets of size c with doubled rank sum s.
  std::vector<std::vector<double>> ways(k + 1, std::vector<double>(max_sum + 1, 0.0));
  ways[0][0] = 1.0;
  for (long r : ranks2) {
    for (size_t c = k; c >= 1; --c) {
      for (long s = max_sum; s >= r; --s) ways[c][s] += ways[c - 1][s - r];
    }
  }
  double total = 0.0, lo = 0.0, hi = 0.0;
  for (long s = 0; s <= max_sum; ++s) {
    const double n = ways[k][s];
    total += n;
    if (s <= w2) lo += n;
    if (s >= w2) hi += n;
  }
  return {lo / total, hi / total};
}

}  // namespace

RankSumResult RankSum(const std::vector<double>& x_in, const std::vector<double>& y_in,
                      double alpha, RankSumMethod method) {
  CheckSample(x_in, "x");
  CheckSample(y_in, "y");
  if (!(alpha > 0.0 && alpha < 1.0)) {
    throw InputError("rank-sum: alpha " + std::to_string(alpha) + " is outside (0, 1)");
  }
  // MATLAB ranks the smaller sample; with equal sizes it keeps x.
  const bool swap = x_in.size() > y_in.size();
  const std::vector<double>& x = swap ? y_in : x_in;
  const std::vector<double>& y = swap ? x_in : y_in;
  const size_t nx = x.size(), ny = y.size(), n = nx + ny;

  std::vector<double> pooled(x);
  pooled.insert(pooled.end(), y.begin(), y.end());
  double tie_sum = 0.0;
  const std::vector<long> ranks2 = DoubledMidRanks(pooled, &tie_sum);
  long w2 = 0;
  for (size_t i = 0; i < nx; ++i) w2 += ranks2[i];

  RankSumResult out;
  out.w = 0.5 * static_cast<double>(w2);
  const bool exact = method == RankSumMethod::kExact ||
                     (method == RankSumMethod::kAuto && nx < 10 && n < 20);
  if (exact) {
    // The subset-count table grows as n·nx·Σranks; beyond ~100 values the
    // normal approximation is accurate far below any α anyone uses.
    constexpr size_t kMaxExactSize = 100;
    if (n > kMaxExactSize) {
      throw InputError("rank-sum: exact method requested for " + std::to_string(n) +
                       " values (at most " + std::to_string(kMaxExactSize) + ")");
    }
    const auto [lo, hi] = ExactTails(ranks2, nx, w2);
    out.p = std::min(1.0, 2.0 * std::min(lo, hi));
    out.exact = true;
  } else {
    const double dn = static_cast<double>(n);
    const double mean = static_cast<double>(nx) * (dn + 1.0) / 2.0;
    const double var = static_cast<double>(nx) * static_cast<double>(ny) / 12.0 *
                       ((dn + 1.0) - tie_sum / (dn * (dn - 1.0)));
    const double wc = out.w - mean;
    if (var > 0.0) {
      const double sign = wc > 0.0 ? 1.0 : (wc < 0.0 ? -1.0 : 0.0);
      out.z = (wc - 0.5 * sign) / std::sqrt(var);
      out.p = std::erfc(std::fabs(out.z) / std::sqrt(2.0));  // = 2·Φ(−|z|)
    } else {
      out.p = 1.0;  // every value tied: no evidence of a difference
    }
  }
  out.significant = out.p < alpha;
  return out;
}

}  // namespace ankletune::gait
