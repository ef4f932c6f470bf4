// False nearest neighbours: against a brute-force count written here, and
// the known embedding dimensions of a circle (2) and the Lorenz attractor (3).
#include "gait/fnn.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "datasets/input_error.h"
#include "gait/ami.h"
#include "tests/gait/stability_signals.h"

namespace ankletune::gait {
namespace {

constexpr double kFractionTolerance = 1e-12;

double BruteFraction(const std::vector<double>& x, size_t d, size_t tau, double r_tol,
                     double a_tol) {
  const size_t count = x.size() - d * tau;
  double mean = 0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  double ss = 0;
  for (double v : x) ss += (v - mean) * (v - mean);
  const double r_a = std::sqrt(ss / static_cast<double>(x.size()));
  double valid = 0, fals = 0;
  for (size_t n = 0; n < count; ++n) {
    double best = std::numeric_limits<double>::infinity();
    size_t r = 0;
    for (size_t k = 0; k < count; ++k) {
      if (k == n) continue;
      double s = 0;
      for (size_t m = 0; m < d; ++m) s += (x[n + m * tau] - x[k + m * tau]) * (x[n + m * tau] - x[k + m * tau]);
      if (s < best) {
        best = s;
        r = k;
      }
    }
    if (!(best > 0)) continue;
    valid += 1;
    const double rd = std::sqrt(best);
    const double extra = std::fabs(x[n + d * tau] - x[r + d * tau]);
    const double rd1 = std::sqrt(best + extra * extra);
    if (extra / rd > r_tol || rd1 / r_a > a_tol) fals += 1;
  }
  return fals / valid;
}

TEST(Fnn, FractionMatchesBruteForce) {
  const std::vector<double> x = testing::LorenzX(2000, 1000);
  FnnOptions o;
  for (size_t d = 1; d <= 4; ++d) {
    EXPECT_NEAR(FalseNeighbourFraction(x, d, 12, o), BruteFraction(x, d, 12, o.r_tol, o.a_tol),
                kFractionTolerance)
        << "d = " << d;
  }
}

TEST(Fnn, CircleNeedsTwoDimensions) {
  // Noise-free, period 30π samples (irrational, so no sample ever repeats
  // exactly and the neighbours are true neighbours on the closed curve).
  std::vector<double> x(8000);
  for (size_t i = 0; i < x.size(); ++i) x[i] = std::sin(2 * M_PI * static_cast<double>(i) / (30.0 * M_PI));
  const FnnResult r = FalseNearestNeighbours(x, 23, FnnOptions{});
  EXPECT_EQ(r.dim, 2u) << r.fraction[0] << " " << r.fraction[1] << " " << (r.fraction.size() > 2 ? r.fraction[2] : -1);
  EXPECT_GT(r.fraction[0], 0.1);  // on a line the two branches of the sine fold together
}

TEST(Fnn, LorenzNeedsThreeDimensions) {
  const std::vector<double> x = testing::LorenzX(10000, 2000);
  const size_t tau = FirstMinimumDelay(x, AmiOptions{}).delay;
  const FnnResult r = FalseNearestNeighbours(x, tau, FnnOptions{});
  EXPECT_EQ(r.dim, 3u) << "fractions: " << r.fraction[0] << " " << r.fraction[1];
}

TEST(Fnn, RejectsBadInput) {
  FnnOptions o;
  EXPECT_THROW(FalseNearestNeighbours(std::vector<double>(1000, 2.0), 5, o), datasets::InputError);
  EXPECT_THROW(FalseNearestNeighbours(testing::LorenzX(50, 10), 60, o), datasets::InputError);
  o.threshold = 0.0;
  EXPECT_THROW(FalseNearestNeighbours(testing::LorenzX(1000, 10), 5, o), datasets::InputError);
}

}  // namespace
}  // namespace ankletune::gait
