// Rank-sum p-values against a textbook implementation written here (Gibbons
// & Chakraborti: mid-ranks, tie-corrected variance, continuity correction;
// exact null distribution by enumerating every assignment of ranks) and
// against scipy.stats.mannwhitneyu run by Debian's /usr/bin/python3.
#include "gait/ranksum.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

constexpr double kPTolerance = 1e-6;

// Mid-rank of each pooled value by counting: rank = #less + (#equal + 1)/2.
std::vector<double> TextbookRanks(const std::vector<double>& pooled) {
  std::vector<double> r(pooled.size());
  for (size_t i = 0; i < pooled.size(); ++i) {
    double less = 0, equal = 0;
    for (double v : pooled) {
      if (v < pooled[i]) less += 1;
      if (v == pooled[i]) equal += 1;
    }
    r[i] = less + (equal + 1) / 2;
  }
  return r;
}

double TextbookNormalP(std::vector<double> x, std::vector<double> y) {
  if (x.size() > y.size()) std::swap(x, y);
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  const std::vector<double> r = TextbookRanks(pooled);
  double w = 0;
  for (size_t i = 0; i < x.size(); ++i) w += r[i];
  const double m = static_cast<double>(x.size()), n = static_cast<double>(y.size());
  const double big_n = m + n;
  // Tie groups: Σ(t³ − t), each group counted once via its sorted run.
  std::vector<double> s = pooled;
  std::sort(s.begin(), s.end());
  double ties = 0;
  for (size_t i = 0; i < s.size();) {
    size_t j = i;
    while (j < s.size() && s[j] == s[i]) ++j;
    const double t = static_cast<double>(j - i);
    ties += t * t * t - t;
    i = j;
  }
  const double ew = m * (big_n + 1) / 2;
  const double vw = m * n / 12 * (big_n + 1 - ties / (big_n * (big_n - 1)));
  const double dev = std::fabs(w - ew) - 0.5;
  const double z = std::max(dev, 0.0) / std::sqrt(vw);
  // Two-sided: 2·(1 − Φ(z)) with Φ from erf.
  return std::min(1.0, 2.0 * (1.0 - 0.5 * (1.0 + std::erf(z / std::sqrt(2.0)))));
}

double TextbookExactP(std::vector<double> x, std::vector<double> y) {
  if (x.size() > y.size()) std::swap(x, y);
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  const std::vector<double> r = TextbookRanks(pooled);
  double w = 0;
  for (size_t i = 0; i < x.size(); ++i) w += r[i];
  // Enumerate all C(N, m) subsets by recursion.
  double total = 0, lo = 0, hi = 0;
  std::function<void(size_t, size_t, double)> rec = [&](size_t start, size_t left, double sum) {
    if (left == 0) {
      total += 1;
      if (sum <= w + 1e-9) lo += 1;
      if (sum >= w - 1e-9) hi += 1;
      return;
    }
    for (size_t i = start; i + left <= r.size(); ++i) rec(i + 1, left - 1, sum + r[i]);
  };
  rec(0, x.size(), 0.0);
  return std::min(1.0, 2.0 * std::min(lo, hi) / total);
}

std::vector<double> Sample(std::mt19937& rng, size_t n, double mean, double sd, double round_to) {
  std::normal_distribution<double> dist(mean, sd);
  std::vector<double> v(n);
  for (auto& x : v) {
    x = dist(rng);
    if (round_to > 0) x = std::round(x / round_to) * round_to;
  }
  return v;
}

TEST(RankSum, NormalApproximationMatchesTextbook) {
  std::mt19937 rng(42);
  for (int trial = 0; trial < 20; ++trial) {
    const size_t nx = 10 + static_cast<size_t>(trial) * 9;
    const size_t ny = 175 - static_cast<size_t>(trial) * 3;
    // Coarse rounding creates many ties, exercising the tie correction.
    const double round_to = trial % 2 == 0 ? 1.0 : 0.0;
    const auto x = Sample(rng, nx, 20.0 + 0.2 * trial, 6.0, round_to);
    const auto y = Sample(rng, ny, 22.0, 7.0, round_to);
    const RankSumResult r = RankSum(x, y);
    EXPECT_FALSE(r.exact);
    EXPECT_NEAR(r.p, TextbookNormalP(x, y), kPTolerance) << "trial " << trial;
    EXPECT_EQ(r.significant, r.p < 0.01);
  }
}

TEST(RankSum, ExactMatchesEnumerationWithAndWithoutTies) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 12; ++trial) {
    const size_t nx = 3 + static_cast<size_t>(trial % 6);
    const size_t ny = 4 + static_cast<size_t>(trial % 5);
    const double round_to = trial % 3 == 0 ? 0.0 : 2.0;
    const auto x = Sample(rng, nx, 10.0, 3.0, round_to);
    const auto y = Sample(rng, ny, 12.0, 3.0, round_to);
    const RankSumResult r = RankSum(x, y);
    EXPECT_TRUE(r.exact);
    EXPECT_NEAR(r.p, TextbookExactP(x, y), kPTolerance) << "trial " << trial;
  }
}

TEST(RankSum, KnownSmallCase) {
  // x entirely below y, m = n = 4: W = 10 is the minimum of C(8,4) = 70
  // assignments, so p = 2/70.
  const RankSumResult r = RankSum({1, 2, 3, 4}, {5, 6, 7, 8});
  EXPECT_NEAR(r.p, 2.0 / 70.0, kPTolerance);
  EXPECT_DOUBLE_EQ(r.w, 10.0);
}

std::string Join(const std::vector<double>& v) {
  std::ostringstream s;
  s.precision(17);
  for (size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
  return s.str();
}

TEST(RankSum, MatchesScipyMannWhitneyu) {
  if (std::system("/usr/bin/python3 -c 'import scipy' 2>/dev/null") != 0) {
    GTEST_SKIP() << "Debian /usr/bin/python3 with scipy not available (scripts/setup)";
  }
  // One interpreter for all trials: importing scipy dominates the run time.
  std::mt19937 rng(2024);
  std::vector<std::vector<double>> xs, ys;
  std::string script = "from scipy.stats import mannwhitneyu\n";
  for (int trial = 0; trial < 4; ++trial) {
    xs.push_back(Sample(rng, 175, 24.0 + trial, 6.5, trial % 2 ? 0.5 : 0.0));
    ys.push_back(Sample(rng, 175, 24.9, 6.6, trial % 2 ? 0.5 : 0.0));
    script += "print(repr(mannwhitneyu([" + Join(xs.back()) + "],[" + Join(ys.back()) +
              "], use_continuity=True, alternative='two-sided', method='asymptotic').pvalue))\n";
  }
  const std::string path = std::string(ANKLETUNE_BINARY_DIR) + "/ranksum_scipy_reference.py";
  {
    FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(script.c_str(), f);
    std::fclose(f);
  }
  FILE* pipe = popen(("/usr/bin/python3 " + path).c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  for (int trial = 0; trial < 4; ++trial) {
    double p_scipy = -1;
    ASSERT_EQ(std::fscanf(pipe, "%lf", &p_scipy), 1);
    EXPECT_NEAR(RankSum(xs[trial], ys[trial]).p, p_scipy, kPTolerance) << "trial " << trial;
  }
  pclose(pipe);
  std::remove(path.c_str());
}

TEST(RankSum, RejectsBadSamples) {
  EXPECT_THROW(RankSum({}, {1.0}), datasets::InputError);
  EXPECT_THROW(RankSum({1.0, std::nan("")}, {1.0}), datasets::InputError);
  EXPECT_THROW(RankSum({1.0}, {2.0}, 0.0), datasets::InputError);
}

TEST(RankSum, AllTiedGivesPOne) {
  const RankSumResult r = RankSum(std::vector<double>(30, 1.0), std::vector<double>(30, 1.0));
  EXPECT_DOUBLE_EQ(r.p, 1.0);
  EXPECT_FALSE(r.significant);
}

}  // namespace
}  // namespace ankletune::gait
