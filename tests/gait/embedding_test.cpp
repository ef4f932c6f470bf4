// The k-d tree neighbour search with a temporal exclusion window must give
// exactly the brute-force answer.
#include "gait/embedding.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

TEST(Embedding, CoordinatesAreDelayedSamples) {
  std::vector<double> x(20);
  for (size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i);
  const Embedding e = DelayEmbed(x, 3, 4);
  ASSERT_EQ(e.n_points, 20u - 8u);
  EXPECT_EQ(e.point(5)[0], 5.0);
  EXPECT_EQ(e.point(5)[1], 9.0);
  EXPECT_EQ(e.point(5)[2], 13.0);
  EXPECT_THROW(DelayEmbed(x, 3, 10), datasets::InputError);
  EXPECT_THROW(DelayEmbed(x, 0, 1), datasets::InputError);
}

// Brute force: the first index with the smallest squared distance among
// indexed points outside the window.
size_t BruteNearest(const Embedding& e, size_t n_indexed, size_t q, size_t exclusion,
                    double* best2, size_t lo = 0) {
  size_t best = kNoNeighbour;
  *best2 = std::numeric_limits<double>::infinity();
  for (size_t j = lo; j < n_indexed; ++j) {
    const size_t gap = j > q ? j - q : q - j;
    if (gap <= exclusion) continue;
    double d2 = 0;
    for (size_t m = 0; m < e.dim; ++m) {
      const double diff = e.point(q)[m] - e.point(j)[m];
      d2 += diff * diff;
    }
    if (d2 < *best2) {
      *best2 = d2;
      best = j;
    }
  }
  return best;
}

void ExpectSameAsBruteForce(const std::vector<double>& x, size_t dim, size_t delay,
                            size_t exclusion, size_t n_indexed_less) {
  const Embedding e = DelayEmbed(x, dim, delay);
  const size_t n_indexed = e.n_points - n_indexed_less;
  const NeighbourIndex index(e, n_indexed);
  size_t mismatches = 0;
  for (size_t q = 0; q < e.n_points; ++q) {
    double tree2 = 0, brute2 = 0, hinted2 = 0;
    const size_t a = index.Nearest(e.point(q), q, exclusion, &tree2);
    const size_t b = BruteNearest(e, n_indexed, q, exclusion, &brute2);
    // Any hint (good, bad, excluded, out of range) leaves the answer alone.
    const size_t hint = (q * 7919) % (n_indexed + 5);
    const size_t c = index.Nearest(e.point(q), q, exclusion, &hinted2, hint);
    if (a != b || c != b) ++mismatches;
    if (a != kNoNeighbour) {
      // Same point, so the same squared distance up to summation order.
      EXPECT_NEAR(tree2, brute2, 1e-12 * (1.0 + brute2));
    }
  }
  EXPECT_EQ(mismatches, 0u) << "d = " << dim << ", exclusion = " << exclusion;

  // Restricted to a range of candidates, and two searches in one walk
  // (exclusion 0 over everything, `exclusion` below a limit).
  const size_t lo = n_indexed / 5, hi = n_indexed - n_indexed / 4;
  size_t range_mismatches = 0, two_mismatches = 0;
  for (size_t q = 0; q < e.n_points; q += 3) {
    double r2 = 0, b2 = 0;
    const size_t r = index.NearestInRange(e.point(q), q, exclusion, lo, hi, &r2,
                                          (q * 31) % (n_indexed + 3));
    if (r != BruteNearest(e, hi, q, exclusion, &b2, lo)) ++range_mismatches;
    const NeighbourIndex::Pair two =
        index.NearestTwo(e.point(q), q, 0, (q * 13) % n_indexed, kNoNeighbour, exclusion, hi,
                         (q * 7) % n_indexed);
    double a2 = 0, c2 = 0;
    if (two.a != BruteNearest(e, n_indexed, q, 0, &a2) ||
        two.b != BruteNearest(e, hi, q, exclusion, &c2)) {
      ++two_mismatches;
    }
  }
  EXPECT_EQ(range_mismatches, 0u) << "d = " << dim << ", exclusion = " << exclusion;
  EXPECT_EQ(two_mismatches, 0u) << "d = " << dim << ", exclusion = " << exclusion;
}

TEST(Embedding, KdTreeMatchesBruteForceOnNoisyOscillation) {
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<double> x(3000);
  for (size_t i = 0; i < x.size(); ++i) {
    const double t = static_cast<double>(i) / 100.0;
    x[i] = std::sin(2 * M_PI * t) + 0.4 * std::sin(4 * M_PI * t + 0.3) + noise(rng);
  }
  ExpectSameAsBruteForce(x, 1, 1, 0, 0);      // d = 1: the sorted-line index
  ExpectSameAsBruteForce(x, 1, 1, 100, 700);  // with a window and a partial index
  ExpectSameAsBruteForce(x, 3, 10, 100, 0);
  ExpectSameAsBruteForce(x, 5, 8, 100, 1000);  // queries beyond the indexed set
}

TEST(Embedding, KdTreeMatchesBruteForceWithExactTies) {
  // Values on a coarse grid make many equal distances: the smaller index must
  // win as in the scan.
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> level(0, 5);
  std::vector<double> x(2500);
  for (auto& v : x) v = level(rng);
  ExpectSameAsBruteForce(x, 1, 1, 0, 0);
  ExpectSameAsBruteForce(x, 1, 1, 20, 400);
  ExpectSameAsBruteForce(x, 2, 3, 20, 0);
  ExpectSameAsBruteForce(x, 4, 1, 0, 0);
}

TEST(Embedding, NoNeighbourWhenWindowCoversAll) {
  const std::vector<double> x = {0, 1, 2, 3, 4, 5};
  const Embedding e = DelayEmbed(x, 1, 1);
  const NeighbourIndex index(e);
  double d2 = 0;
  EXPECT_EQ(index.Nearest(e.point(2), 2, 10, &d2), kNoNeighbour);
  EXPECT_EQ(index.Nearest(e.point(0), 0, 4, &d2), 5u);
}

}  // namespace
}  // namespace ankletune::gait
