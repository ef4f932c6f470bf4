// A tensor-product uniform cubic B-spline surface S(x, y) on a rectangle.
//
// S(x, y) = sum_a sum_b B_a(t) B_b(u) c[i+a][j+b]   (a, b = 0..3)
// with the uniform cubic B-spline basis (de Boor, "A Practical Guide to
// Splines", 1978, ch. IX; the uniform case in matrix form, e.g. Qin 2000):
//   B0 = (1-t)^3/6, B1 = (3t^3 - 6t^2 + 4)/6, B2 = (-3t^3 + 3t^2 + 3t + 1)/6,
//   B3 = t^3/6,
// where i = floor((x - x_min)/h_x) is the knot interval (nx - 3 intervals span
// [x_min, x_max]) and t the position inside it. Outside the rectangle the end
// interval's polynomial is continued (extrapolation; callers flag it).
//
// S is linear in the control points, which is what makes the fit in
// ident/lut_fit.cpp a sparse (robust) least-squares problem: each sample
// touches 16 of the nx*ny control points. Since the basis is non-negative,
// dS/dx > 0 everywhere if every forward difference c[i+1][j] - c[i][j] > 0.
#pragma once

#include <array>
#include <vector>

namespace ankletune::ident {

// The 16 control-point indices and weights of one point (row-major, c[i*ny+j]).
struct SplineStencil {
  int first_index = 0;  // index of c[i][j]; the others are first + a*ny + b
  std::array<double, 4> wx{};
  std::array<double, 4> wy{};
};

class BsplineSurface {
 public:
  BsplineSurface() = default;
  // nx, ny >= 4 control points per axis; x_max > x_min, y_max > y_min.
  BsplineSurface(int nx, int ny, double x_min, double x_max, double y_min, double y_max);

  int nx() const { return nx_; }
  int ny() const { return ny_; }
  int num_control_points() const { return nx_ * ny_; }
  double x_min() const { return x_min_; }
  double x_max() const { return x_max_; }
  double y_min() const { return y_min_; }
  double y_max() const { return y_max_; }
  double knot_step_x() const { return hx_; }
  double knot_step_y() const { return hy_; }

  std::vector<double>& control_points() { return c_; }
  const std::vector<double>& control_points() const { return c_; }

  // Basis weights of S at (x, y); the same weights give S for any control
  // points, so fits precompute them once per sample.
  SplineStencil Stencil(double x, double y) const;
  // Weights of dS/dx at (x, y) (same layout as Stencil).
  SplineStencil StencilDx(double x, double y) const;
  // Weights of dS/dy at (x, y).
  SplineStencil StencilDy(double x, double y) const;

  double Evaluate(double x, double y) const;
  double DerivativeX(double x, double y) const;
  double DerivativeY(double x, double y) const;
  // sum of weights * c for any control-point vector of this layout.
  static double Apply(const SplineStencil& s, int ny, const double* c);

 private:
  int nx_ = 0, ny_ = 0;
  double x_min_ = 0, x_max_ = 1, y_min_ = 0, y_max_ = 1;
  double hx_ = 1, hy_ = 1;
  std::vector<double> c_;
};

}  // namespace ankletune::ident
