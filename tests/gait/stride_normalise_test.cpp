#include "gait/stride_normalise.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-9;

TEST(StrideNormalise, StridesOfDifferentLengthMapToTheSamePhase) {
  // x(t) = sin(2π · phase of t within its stride): every normalised stride
  // must read sin(2π j/N), whatever its duration (up to the linear
  // interpolation of a 10 kHz clock).
  const std::vector<double> strikes = {0.5, 1.9, 3.5, 4.8};
  std::vector<double> t, x;
  for (int i = 0; i <= 60000; ++i) {
    const double ti = 1e-4 * i;
    t.push_back(ti);
    double phase = datasets::kNaN;
    for (size_t k = 0; k + 1 < strikes.size(); ++k) {
      if (ti >= strikes[k] && ti < strikes[k + 1]) phase = (ti - strikes[k]) / (strikes[k + 1] - strikes[k]);
    }
    x.push_back(std::isnan(phase) ? 0.0 : std::sin(2 * M_PI * phase));
  }
  constexpr size_t kN = 50;
  const std::vector<double> out = NormaliseStrides(t, x, strikes, kN);
  ASSERT_EQ(out.size(), 3 * kN);
  for (size_t k = 0; k < 3; ++k) {
    for (size_t j = 1; j < kN; ++j) {
      EXPECT_NEAR(out[k * kN + j], std::sin(2 * M_PI * j / kN), 1e-3) << k << " " << j;
    }
  }
}

TEST(StrideNormalise, LinearSignalIsInterpolatedExactly) {
  std::vector<double> t, x;
  for (int i = 0; i <= 300; ++i) {
    t.push_back(0.01 * i);
    x.push_back(2.0 + 3.0 * 0.01 * i);
  }
  const std::vector<double> out = NormaliseStrides(t, x, {0.123, 1.456, 2.9}, 10);
  for (size_t j = 0; j < 10; ++j) {
    EXPECT_NEAR(out[j], 2.0 + 3.0 * (0.123 + 1.333 * j / 10.0), kTolerance);
    EXPECT_NEAR(out[10 + j], 2.0 + 3.0 * (1.456 + 1.444 * j / 10.0), kTolerance);
  }
}

TEST(StrideNormalise, RejectsBadBoundaries) {
  const std::vector<double> t = {0, 1, 2, 3}, x = {0, 1, 2, 3};
  EXPECT_THROW(NormaliseStrides(t, x, {0.5}, 10), datasets::InputError);
  EXPECT_THROW(NormaliseStrides(t, x, {1.0, 0.5}, 10), datasets::InputError);
  EXPECT_THROW(NormaliseStrides(t, x, {0.5, 3.5}, 10), datasets::InputError);
}

TEST(StrideNormalise, LongestContiguousRunSkipsHoles) {
  std::vector<Stride> s;
  auto add = [&](double a, double b, bool kept) {
    Stride st;
    st.start_s = a;
    st.end_s = b;
    st.kept = kept;
    s.push_back(st);
  };
  add(0, 1, true);
  add(1, 2, true);
  add(2, 3, false);  // excluded: breaks the run
  add(3, 4, true);
  add(4, 5, true);
  add(5, 6, true);
  add(6.5, 7.5, true);  // gap in time: breaks the run
  EXPECT_EQ(LongestContiguousRun(s), (std::vector<double>{3, 4, 5, 6}));
  EXPECT_TRUE(LongestContiguousRun({}).empty());
}

}  // namespace
}  // namespace ankletune::gait
