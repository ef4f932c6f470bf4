// The cubic B-spline surface against closed-form facts (partition of unity,
// exact reproduction of bilinear functions at Greville abscissae) and against
// scipy.interpolate.BSpline (Debian's /usr/bin/python3) for random control
// points.
#include "ident/bspline_surface.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace ankletune::ident {
namespace {

constexpr double kTolerance = 1e-12;
constexpr double kScipyTolerance = 1e-10;

TEST(BsplineSurface, PartitionOfUnity) {
  BsplineSurface s(7, 5, -1.0, 2.0, 0.0, 0.5);
  for (auto& c : s.control_points()) c = 1.0;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-1.0, 2.0), uy(0.0, 0.5);
  for (int k = 0; k < 200; ++k) {
    const double x = ux(rng), y = uy(rng);
    EXPECT_NEAR(s.Evaluate(x, y), 1.0, kTolerance);
    EXPECT_NEAR(s.DerivativeX(x, y), 0.0, kTolerance);
    EXPECT_NEAR(s.DerivativeY(x, y), 0.0, kTolerance);
  }
}

// f = a + b x + c y + d x y is reproduced exactly when control point (i, j)
// takes f at the Greville abscissa x_min + (i - 1) h_x, y_min + (j - 1) h_y.
TEST(BsplineSurface, ReproducesBilinearFunctions) {
  const double a = 1.5, b = -2.0, c = 0.75, d = 3.0;
  auto f = [&](double x, double y) { return a + b * x + c * y + d * x * y; };
  BsplineSurface s(9, 6, -0.01, 0.02, -0.4, 0.3);
  for (int i = 0; i < s.nx(); ++i)
    for (int j = 0; j < s.ny(); ++j)
      s.control_points()[i * s.ny() + j] =
          f(s.x_min() + (i - 1) * s.knot_step_x(), s.y_min() + (j - 1) * s.knot_step_y());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(-0.01, 0.02), uy(-0.4, 0.3);
  for (int k = 0; k < 200; ++k) {
    const double x = ux(rng), y = uy(rng);
    EXPECT_NEAR(s.Evaluate(x, y), f(x, y), kTolerance);
    EXPECT_NEAR(s.DerivativeX(x, y), b + d * y, 1e-9);
    EXPECT_NEAR(s.DerivativeY(x, y), c + d * x, 1e-9);
  }
  // Continued past the edge, the end polynomial still reproduces f.
  EXPECT_NEAR(s.Evaluate(0.03, 0.5), f(0.03, 0.5), 1e-9);
}

TEST(BsplineSurface, RejectsTooFewControlPointsAndEmptyDomain) {
  EXPECT_THROW(BsplineSurface(3, 5, 0.0, 1.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(BsplineSurface(5, 5, 1.0, 1.0, 0.0, 1.0), std::invalid_argument);
}

TEST(BsplineSurface, MatchesScipyBSpline) {
  if (!std::filesystem::exists("/usr/bin/python3")) GTEST_SKIP() << "no /usr/bin/python3";
  const int nx = 8, ny = 6;
  BsplineSurface s(nx, ny, -0.006, 0.010, -0.35, 0.26);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> g(0.0, 10.0);
  for (auto& c : s.control_points()) c = g(rng);
  std::uniform_real_distribution<double> ux(-0.006, 0.010), uy(-0.35, 0.26);
  std::vector<std::array<double, 2>> pts(50);
  for (auto& p : pts) p = {ux(rng), uy(rng)};

  const auto dir = std::filesystem::temp_directory_path() / ("bspline_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream in(dir / "in.txt");
    in.precision(17);
    in << nx << " " << ny << " " << s.x_min() << " " << s.knot_step_x() << " " << s.y_min() << " "
       << s.knot_step_y() << "\n";
    for (double c : s.control_points()) in << c << " ";
    in << "\n";
    for (const auto& p : pts) in << p[0] << " " << p[1] << "\n";
  }
  // Uniform knots t_k = min + (k - 3) h, k = 0..n+3: the spline's nx - 3
  // intervals cover [min, max].
  const std::string script =
      "import numpy as np\n"
      "from scipy.interpolate import BSpline\n"
      "f = open(r'" + (dir / "in.txt").string() + "').read().split('\\n')\n"
      "nx, ny, x0, hx, y0, hy = f[0].split()\n"
      "nx, ny = int(nx), int(ny); x0, hx, y0, hy = map(float, (x0, hx, y0, hy))\n"
      "c = np.array(f[1].split(), float).reshape(nx, ny)\n"
      "tx = x0 + (np.arange(nx + 4) - 3) * hx\n"
      "ty = y0 + (np.arange(ny + 4) - 3) * hy\n"
      "bx = BSpline(tx, np.eye(nx), 3); by = BSpline(ty, np.eye(ny), 3)\n"
      "dbx = bx.derivative()\n"
      "for line in f[2:]:\n"
      "    if not line.strip(): continue\n"
      "    x, y = map(float, line.split())\n"
      "    print('%.17g %.17g' % (bx(x) @ c @ by(y), dbx(x) @ c @ by(y)))\n";
  {
    std::ofstream py(dir / "ref.py");
    py << script;
  }
  const std::string cmd = "/usr/bin/python3 " + (dir / "ref.py").string() + " > " +
                          (dir / "out.txt").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream out(dir / "out.txt");
  std::stringstream all;
  all << out.rdbuf();
  if (rc != 0) {
    std::filesystem::remove_all(dir);
    if (all.str().find("No module named") != std::string::npos) GTEST_SKIP() << all.str();
    FAIL() << "python failed: " << all.str();
  }
  std::istringstream lines(all.str());
  for (const auto& p : pts) {
    double ref = 0.0, ref_dx = 0.0;
    ASSERT_TRUE(lines >> ref >> ref_dx) << all.str();
    EXPECT_NEAR(s.Evaluate(p[0], p[1]), ref, kScipyTolerance * (1.0 + std::abs(ref)));
    EXPECT_NEAR(s.DerivativeX(p[0], p[1]), ref_dx, kScipyTolerance * (1.0 + std::abs(ref_dx)));
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ankletune::ident
