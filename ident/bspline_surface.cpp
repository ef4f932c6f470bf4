// Uniform cubic B-spline surface (see bspline_surface.h for the formulas).
#include "ident/bspline_surface.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace ankletune::ident {
namespace {

// Knot interval of x and the local coordinate t (may leave [0, 1] outside
// the domain, which continues the end polynomial).
void Locate(double x, double x_min, double h, int n_intervals, int* interval, double* t) {
  const double s = (x - x_min) / h;
  int i = static_cast<int>(std::floor(s));
  i = std::clamp(i, 0, n_intervals - 1);
  *interval = i;
  *t = s - i;
}

std::array<double, 4> Basis(double t) {
  const double t2 = t * t, t3 = t2 * t, m = 1.0 - t;
  return {m * m * m / 6.0, (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
          (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0, t3 / 6.0};
}

// d/dt of Basis, divided by the knot step to give d/dx.
std::array<double, 4> BasisDerivative(double t, double h) {
  const double t2 = t * t, m = 1.0 - t;
  return {-0.5 * m * m / h, (1.5 * t2 - 2.0 * t) / h, (-1.5 * t2 + t + 0.5) / h, 0.5 * t2 / h};
}

}  // namespace

BsplineSurface::BsplineSurface(int nx, int ny, double x_min, double x_max, double y_min,
                               double y_max)
    : nx_(nx), ny_(ny), x_min_(x_min), x_max_(x_max), y_min_(y_min), y_max_(y_max) {
  if (nx < 4 || ny < 4) {
    throw std::invalid_argument("BsplineSurface: need >= 4 control points per axis, got " +
                                std::to_string(nx) + "x" + std::to_string(ny));
  }
  if (!(x_max > x_min) || !(y_max > y_min)) {
    throw std::invalid_argument("BsplineSurface: empty domain");
  }
  hx_ = (x_max - x_min) / (nx - 3);
  hy_ = (y_max - y_min) / (ny - 3);
  c_.assign(static_cast<size_t>(nx) * ny, 0.0);
}

SplineStencil BsplineSurface::Stencil(double x, double y) const {
  int i, j;
  double t, u;
  Locate(x, x_min_, hx_, nx_ - 3, &i, &t);
  Locate(y, y_min_, hy_, ny_ - 3, &j, &u);
  return {i * ny_ + j, Basis(t), Basis(u)};
}

SplineStencil BsplineSurface::StencilDx(double x, double y) const {
  int i, j;
  double t, u;
  Locate(x, x_min_, hx_, nx_ - 3, &i, &t);
  Locate(y, y_min_, hy_, ny_ - 3, &j, &u);
  return {i * ny_ + j, BasisDerivative(t, hx_), Basis(u)};
}

SplineStencil BsplineSurface::StencilDy(double x, double y) const {
  int i, j;
  double t, u;
  Locate(x, x_min_, hx_, nx_ - 3, &i, &t);
  Locate(y, y_min_, hy_, ny_ - 3, &j, &u);
  return {i * ny_ + j, Basis(t), BasisDerivative(u, hy_)};
}

double BsplineSurface::Apply(const SplineStencil& s, int ny, const double* c) {
  double sum = 0.0;
  for (int a = 0; a < 4; ++a) {
    const double* row = c + s.first_index + a * ny;
    const double inner = s.wy[0] * row[0] + s.wy[1] * row[1] + s.wy[2] * row[2] + s.wy[3] * row[3];
    sum += s.wx[a] * inner;
  }
  return sum;
}

double BsplineSurface::Evaluate(double x, double y) const {
  return Apply(Stencil(x, y), ny_, c_.data());
}
double BsplineSurface::DerivativeX(double x, double y) const {
  return Apply(StencilDx(x, y), ny_, c_.data());
}
double BsplineSurface::DerivativeY(double x, double y) const {
  return Apply(StencilDy(x, y), ny_, c_.data());
}

}  // namespace ankletune::ident
