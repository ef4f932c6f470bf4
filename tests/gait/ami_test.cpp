// AMI against a histogram mutual information computed here with maps, and
// the first minimum of a sine at a quarter period.
#include "gait/ami.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

constexpr double kMiTolerance = 1e-10;

double ReferenceMi(const std::vector<double>& x, size_t lag, int bins) {
  const double lo = *std::min_element(x.begin(), x.end());
  const double hi = *std::max_element(x.begin(), x.end());
  auto bin = [&](double v) {
    int b = static_cast<int>(std::floor((v - lo) / (hi - lo) * bins));
    return std::min(b, bins - 1);
  };
  std::map<std::pair<int, int>, double> joint;
  std::map<int, double> a, b;
  const size_t n = x.size() - lag;
  for (size_t i = 0; i < n; ++i) {
    joint[{bin(x[i]), bin(x[i + lag])}] += 1.0 / n;
    a[bin(x[i])] += 1.0 / n;
    b[bin(x[i + lag])] += 1.0 / n;
  }
  double mi = 0;
  for (const auto& [ij, p] : joint) mi += p * std::log(p / (a[ij.first] * b[ij.second]));
  return mi;
}

TEST(Ami, MatchesReferenceHistogramEstimator) {
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  std::vector<double> x(4000);
  double ar = 0;
  for (auto& v : x) {
    ar = 0.95 * ar + noise(rng);
    v = ar;
  }
  const std::vector<double> ami = AverageMutualInformation(x, 30, 16);
  for (size_t lag = 0; lag <= 30; lag += 3) {
    EXPECT_NEAR(ami[lag], ReferenceMi(x, lag, 16), kMiTolerance) << "lag " << lag;
  }
  // I(0) is the entropy of the partition; it exceeds any later lag.
  EXPECT_GT(ami[0], ami[1]);
}

TEST(Ami, SineFirstMinimumAtQuarterPeriod) {
  constexpr double kPeriod = 100.0;
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.01);
  std::vector<double> x(10000);
  for (size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * i / kPeriod + 0.1) + noise(rng);
  AmiOptions o;
  o.bins = 32;
  const AmiDelay d = FirstMinimumDelay(x, o);
  // The sine's delay coordinates are most independent at a quarter period.
  EXPECT_NEAR(static_cast<double>(d.delay), kPeriod / 4, 2.0);
  EXPECT_EQ(d.ami.size(), d.delay + 2);
}

TEST(Ami, PlateauThenRiseIsAMinimum) {
  // Exactly periodic data repeat histogram counts; the minimum must not be
  // taken on a flat stretch that keeps falling afterwards.
  std::vector<double> x(10000);
  for (size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * static_cast<double>(i) / 100.0);
  const AmiDelay d = FirstMinimumDelay(x, AmiOptions{});
  for (size_t lag = 1; lag < d.delay; ++lag) EXPECT_GE(d.ami[lag - 1], d.ami[lag]);
  EXPECT_LT(d.ami[d.delay], d.ami[d.delay + 1]);
}

TEST(Ami, RejectsBadSeries) {
  AmiOptions o;
  EXPECT_THROW(FirstMinimumDelay(std::vector<double>(100, 3.0), o), datasets::InputError);
  std::vector<double> x(100, 1.0);
  x[3] = 2.0;
  x[50] = std::nan("");
  EXPECT_THROW(FirstMinimumDelay(x, o), datasets::InputError);
  o.bins = 1;
  EXPECT_THROW(FirstMinimumDelay({1, 2, 3, 4, 5}, o), datasets::InputError);
}

}  // namespace
}  // namespace ankletune::gait
