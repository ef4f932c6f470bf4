// LUT evaluation against closed forms (polynomials each scheme reproduces
// exactly) and against Keys' cubic convolution written as a kernel sum.
#include "controllers/lut.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace ankletune::controllers {
namespace {

constexpr float kFloatTolerance = 2e-5f;
// Cubic sums of four float products carry a few more ulps of rounding.
constexpr double kCubicTolerance = 2e-4;
// O(h^3): halving h should cut the error about 8x; allow for rounding.
constexpr double kMinCubicConvergenceRatio = 5.0;

Lut1d Make1d(float min, float step, int count, double (*f)(double)) {
  Lut1d t{};
  t.x = LutAxis{min, step, static_cast<uint16_t>(count), 0};
  for (int i = 0; i < count; ++i) t.values[i] = static_cast<float>(f(AxisNode(t.x, i)));
  return t;
}

Lut2d Make2d(LutAxis x, LutAxis y, double (*f)(double, double)) {
  Lut2d t{};
  t.x = x;
  t.y = y;
  for (int i = 0; i < x.count; ++i) {
    for (int j = 0; j < y.count; ++j) At(t, i, j) = static_cast<float>(f(AxisNode(x, i), AxisNode(y, j)));
  }
  return t;
}

double Linear(double x) { return 3.0 * x - 2.0; }
double Quadratic(double x) { return 2.0 * x * x - x + 1.0; }
double Bilinear(double x, double y) { return 1.5 + 2.0 * x - 0.5 * y + 0.25 * x * y; }
double TensorQuadratic(double x, double y) { return (x * x - x) * (0.5 * y * y + y + 2.0); }

TEST(Lut1d, LinearReproducesLinesAndNodes) {
  const Lut1d t = Make1d(-1.0f, 0.25f, 9, Linear);
  for (float x = -1.0f; x <= 1.0f; x += 0.0371f) {
    const LutResult r = Evaluate(t, x);
    EXPECT_FALSE(r.out_of_range);
    EXPECT_NEAR(r.value, Linear(x), kFloatTolerance);
  }
  for (int i = 0; i < 9; ++i) EXPECT_EQ(Evaluate(t, AxisNode(t.x, i)).value, t.values[i]);
}

TEST(Lut1d, CubicReproducesQuadraticsUpToTheEdges) {
  // Keys' kernel with his boundary rule is exact for degree <= 2 everywhere.
  const Lut1d t = Make1d(-1.0f, 0.25f, 9, Quadratic);
  for (float x = -1.0f; x <= 1.0f; x += 0.0173f) {
    EXPECT_NEAR(Evaluate(t, x, Interpolation::kCubic).value, Quadratic(x), kCubicTolerance);
  }
}

// Keys (1981) eq. (15), a = -1/2, as a kernel.
double KeysKernel(double s) {
  constexpr double a = -0.5;
  s = std::fabs(s);
  if (s < 1.0) return (a + 2.0) * s * s * s - (a + 3.0) * s * s + 1.0;
  if (s < 2.0) return a * s * s * s - 5.0 * a * s * s + 8.0 * a * s - 4.0 * a;
  return 0.0;
}

TEST(Lut1d, CubicEqualsKeysConvolutionSumInTheInterior) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> val(-3.0f, 3.0f);
  Lut1d t{};
  t.x = LutAxis{0.5f, 0.1f, 20, 0};
  for (int i = 0; i < 20; ++i) t.values[i] = val(rng);
  std::uniform_real_distribution<double> pos(0.5 + 0.1 * 1.0, 0.5 + 0.1 * 17.9);
  for (int n = 0; n < 500; ++n) {
    const double x = pos(rng);
    double ref = 0.0;
    for (int i = 0; i < 20; ++i) {
      ref += static_cast<double>(t.values[i]) * KeysKernel((x - (0.5 + 0.1 * i)) / 0.1);
    }
    EXPECT_NEAR(Evaluate(t, static_cast<float>(x), Interpolation::kCubic).value, ref, kCubicTolerance);
  }
}

TEST(Lut1d, CubicConvergesThirdOrderOnSmoothData) {
  // Keys: O(h^3) interpolation error. Halving h cuts the error ~8x.
  double err[2];
  for (int k = 0; k < 2; ++k) {
    const int n = k == 0 ? 12 : 23;
    Lut1d t{};
    t.x = LutAxis{0.0f, 2.0f / static_cast<float>(n - 1), static_cast<uint16_t>(n), 0};
    for (int i = 0; i < n; ++i) t.values[i] = std::sin(AxisNode(t.x, i));
    err[k] = 0.0;
    for (float x = 0.4f; x < 1.6f; x += 0.001f) {
      err[k] = std::fmax(err[k], std::fabs(static_cast<double>(
                                     Evaluate(t, x, Interpolation::kCubic).value - std::sin(x))));
    }
  }
  EXPECT_GT(err[0] / err[1], kMinCubicConvergenceRatio);
}

TEST(Lut1d, OutOfRangeClampsAndFlags) {
  const Lut1d t = Make1d(-1.0f, 0.25f, 9, Linear);
  LutResult lo = Evaluate(t, -5.0f);
  EXPECT_TRUE(lo.out_of_range);
  EXPECT_EQ(lo.value, t.values[0]);
  LutResult hi = Evaluate(t, 7.0f, Interpolation::kCubic);
  EXPECT_TRUE(hi.out_of_range);
  EXPECT_NEAR(hi.value, t.values[8], kFloatTolerance);
  EXPECT_FALSE(Evaluate(t, 1.0f).out_of_range);  // the last node is inside
  EXPECT_FALSE(Evaluate(t, -1.0f).out_of_range);
  const LutResult nan = Evaluate(t, std::numeric_limits<float>::quiet_NaN());
  EXPECT_TRUE(nan.out_of_range);
  EXPECT_TRUE(std::isfinite(nan.value));
  const LutResult inf = Evaluate(t, std::numeric_limits<float>::infinity());
  EXPECT_TRUE(inf.out_of_range);
  EXPECT_EQ(inf.value, t.values[8]);
}

TEST(Lut2d, BilinearReproducesBilinearFunctions) {
  const Lut2d t = Make2d(LutAxis{-0.01f, 0.002f, 11, 0}, LutAxis{-0.3f, 0.05f, 13, 0}, Bilinear);
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> ux(-0.01f, 0.01f), uy(-0.3f, 0.3f);
  for (int n = 0; n < 1000; ++n) {
    const float x = ux(rng), y = uy(rng);
    const LutResult r = Evaluate(t, x, y);
    EXPECT_FALSE(r.out_of_range);
    EXPECT_NEAR(r.value, Bilinear(x, y), kFloatTolerance);
  }
}

TEST(Lut2d, CubicReproducesTensorQuadraticsEverywhere) {
  const Lut2d t = Make2d(LutAxis{-1.0f, 0.2f, 11, 0}, LutAxis{0.0f, 0.5f, 7, 0}, TensorQuadratic);
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> ux(-1.0f, 1.0f), uy(0.0f, 3.0f);
  for (int n = 0; n < 1000; ++n) {
    const float x = ux(rng), y = uy(rng);
    EXPECT_NEAR(Evaluate(t, x, y, Interpolation::kCubic).value, TensorQuadratic(x, y), kCubicTolerance);
  }
}

TEST(Lut2d, OutOfRangeOnEitherAxisClampsAndFlags) {
  const Lut2d t = Make2d(LutAxis{0.0f, 1.0f, 4, 0}, LutAxis{0.0f, 1.0f, 5, 0}, Bilinear);
  const LutResult a = Evaluate(t, -1.0f, 2.0f);
  EXPECT_TRUE(a.out_of_range);
  EXPECT_NEAR(a.value, Bilinear(0.0, 2.0), kFloatTolerance);
  const LutResult b = Evaluate(t, 1.5f, 9.0f, Interpolation::kCubic);
  EXPECT_TRUE(b.out_of_range);
  EXPECT_NEAR(b.value, Bilinear(1.5, 4.0), kCubicTolerance);
  const LutResult c = Evaluate(t, std::numeric_limits<float>::quiet_NaN(), 1.0f);
  EXPECT_TRUE(c.out_of_range);
  EXPECT_TRUE(std::isfinite(c.value));
}

TEST(Lut2d, TwoNodeAxesStayExactForPlanesInCubicMode) {
  // With two nodes Keys' boundary rule needs three; the axis is extended
  // linearly instead, so a plane is still reproduced.
  const Lut2d t = Make2d(LutAxis{0.0f, 1.0f, 2, 0}, LutAxis{-1.0f, 2.0f, 2, 0},
                         [](double x, double y) { return 1.0 + 2.0 * x - 3.0 * y; });
  for (float x = 0.0f; x <= 1.0f; x += 0.1f) {
    for (float y = -1.0f; y <= 1.0f; y += 0.1f) {
      EXPECT_NEAR(Evaluate(t, x, y, Interpolation::kCubic).value, 1.0 + 2.0 * static_cast<double>(x) - 3.0 * static_cast<double>(y),
                  kCubicTolerance);
    }
  }
}

// Independent bicubic: Keys' kernel sum in double over the node line
// extended by one ghost node at each end (his eq. (25); two-node lines
// linearly), built explicitly rather than folded into weights.
std::vector<double> ExtendLine(const std::vector<double>& f) {
  const size_t n = f.size();
  std::vector<double> e(n + 2);
  for (size_t i = 0; i < n; ++i) e[i + 1] = f[i];
  if (n >= 3) {
    e[0] = 3.0 * f[0] - 3.0 * f[1] + f[2];
    e[n + 1] = 3.0 * f[n - 1] - 3.0 * f[n - 2] + f[n - 3];
  } else {
    e[0] = 2.0 * f[0] - f[1];
    e[n + 1] = 2.0 * f[1] - f[0];
  }
  return e;
}

// Cell and fraction of v on the axis, clamped, in double.
void Cell(const LutAxis& a, double v, int* cell, double* t) {
  const double u = std::clamp((v - static_cast<double>(a.min)) / static_cast<double>(a.step), 0.0,
                              static_cast<double>(a.count - 1));
  *cell = std::min(static_cast<int>(u), a.count - 2);
  *t = u - *cell;
}

double ReferenceBicubic(const Lut2d& lut, double x, double y) {
  const int nx = lut.x.count, ny = lut.y.count;
  // Ghost columns on every row, then ghost rows on every (extended) column.
  std::vector<std::vector<double>> rows(nx);
  for (int i = 0; i < nx; ++i) {
    std::vector<double> r(ny);
    for (int j = 0; j < ny; ++j) r[j] = At(lut, i, j);
    rows[i] = ExtendLine(r);
  }
  std::vector<std::vector<double>> ext(nx + 2, std::vector<double>(ny + 2));
  for (int j = 0; j < ny + 2; ++j) {
    std::vector<double> c(nx);
    for (int i = 0; i < nx; ++i) c[i] = rows[i][j];
    const std::vector<double> ce = ExtendLine(c);
    for (int i = 0; i < nx + 2; ++i) ext[i][j] = ce[i];
  }
  int cx, cy;
  double tx, ty;
  Cell(lut.x, x, &cx, &tx);
  Cell(lut.y, y, &cy, &ty);
  double sum = 0.0;
  for (int a = -1; a <= 2; ++a) {
    for (int b = -1; b <= 2; ++b) {
      sum += KeysKernel(tx - a) * KeysKernel(ty - b) * ext[cx + a + 1][cy + b + 1];
    }
  }
  return sum;
}

TEST(Lut2d, CubicEqualsAnIndependentBicubicInEveryCellEdgesIncluded) {
  std::mt19937 rng(2025);
  std::uniform_real_distribution<float> val(-1.0f, 1.0f);
  const uint16_t counts[] = {2, 3, 4, 5, 9, kLutMaxNodes};
  for (uint16_t cx : counts) {
    for (uint16_t cy : counts) {
      Lut2d t{};
      t.x = LutAxis{-0.02f, 0.004f, cx, 0};
      t.y = LutAxis{-0.5f, 0.125f, cy, 0};
      for (int i = 0; i < cx; ++i) {
        for (int j = 0; j < cy; ++j) At(t, i, j) = val(rng);
      }
      // Points in every cell, at both ends of each cell and on the nodes.
      const double fr[] = {0.0, 0.03, 0.5, 0.97};
      for (int i = 0; i < cx - 1; ++i) {
        for (int j = 0; j < cy - 1; ++j) {
          for (double fx : fr) {
            for (double fy : fr) {
              const float x = AxisNode(t.x, i) + static_cast<float>(fx) * t.x.step;
              const float y = AxisNode(t.y, j) + static_cast<float>(fy) * t.y.step;
              const LutResult r = Evaluate(t, x, y, Interpolation::kCubic);
              ASSERT_NEAR(r.value, ReferenceBicubic(t, x, y), 2e-5)
                  << "counts " << cx << " x " << cy << ", cell " << i << ", " << j;
            }
          }
        }
      }
      // The last nodes and beyond (clamped) too.
      const float xe = AxisMax(t.x), ye = AxisMax(t.y);
      EXPECT_NEAR(Evaluate(t, xe, ye, Interpolation::kCubic).value, ReferenceBicubic(t, xe, ye), 2e-5);
      EXPECT_NEAR(Evaluate(t, xe + 1.0f, t.y.min - 1.0f, Interpolation::kCubic).value,
                  ReferenceBicubic(t, xe, t.y.min), 2e-5);
    }
  }
}

TEST(Lut1d, CubicEqualsAnIndependentCubicInEveryCellEdgesIncluded) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<float> val(-1.0f, 1.0f);
  for (int n : {2, 3, 4, 7, kLutMaxNodes}) {
    Lut1d t{};
    t.x = LutAxis{0.1f, 0.05f, static_cast<uint16_t>(n), 0};
    std::vector<double> f(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) f[i] = t.values[i] = val(rng);
    const std::vector<double> e = ExtendLine(f);
    for (int i = 0; i < n - 1; ++i) {
      for (double fx : {0.0, 0.01, 0.3, 0.5, 0.99}) {
        const float x = AxisNode(t.x, i) + static_cast<float>(fx) * t.x.step;
        int c;
        double tt;
        Cell(t.x, x, &c, &tt);
        double ref = 0.0;
        for (int a = -1; a <= 2; ++a) ref += KeysKernel(tt - a) * e[c + a + 1];
        ASSERT_NEAR(Evaluate(t, x, Interpolation::kCubic).value, ref, 2e-5) << n << " nodes, cell " << i;
      }
    }
  }
}

TEST(LutAxis, Validity) {
  EXPECT_TRUE(IsValidAxis(LutAxis{0.0f, 1.0f, 2, 0}));
  EXPECT_TRUE(IsValidAxis(LutAxis{0.0f, 1.0f, kLutMaxNodes, 0}));
  EXPECT_FALSE(IsValidAxis(LutAxis{0.0f, 1.0f, 1, 0}));
  EXPECT_FALSE(IsValidAxis(LutAxis{0.0f, 1.0f, kLutMaxNodes + 1, 0}));
  EXPECT_FALSE(IsValidAxis(LutAxis{0.0f, 0.0f, 4, 0}));
  EXPECT_FALSE(IsValidAxis(LutAxis{0.0f, -1.0f, 4, 0}));
  EXPECT_FALSE(IsValidAxis(LutAxis{std::numeric_limits<float>::quiet_NaN(), 1.0f, 4, 0}));
  EXPECT_FLOAT_EQ(AxisMax(LutAxis{-1.0f, 0.5f, 5, 0}), 1.0f);
}

}  // namespace
}  // namespace ankletune::controllers
