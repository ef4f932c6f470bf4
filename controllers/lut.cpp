// Regular-grid table evaluation: (bi)linear and Keys cubic convolution.
#include "controllers/lut.h"

#include <cmath>

namespace ankletune::controllers {
namespace {

// Where an input falls on an axis: the cell's lower node and the fraction
// t in [0, 1] within it, after clamping to the axis.
struct AxisPosition {
  int cell;
  float t;
  bool out_of_range;
};

AxisPosition Locate(const LutAxis& axis, float v) {
  const int last = static_cast<int>(axis.count) - 1;
  const float u = (v - axis.min) / axis.step;
  AxisPosition p{0, 0.0f, false};
  // Written so that NaN takes the lower-edge branch.
  if (!(u >= 0.0f)) {
    p.out_of_range = !(u == 0.0f);
    return p;
  }
  if (u >= static_cast<float>(last)) {
    p.out_of_range = u > static_cast<float>(last);
    p.cell = last - 1;
    p.t = 1.0f;
    return p;
  }
  p.cell = static_cast<int>(u);
  if (p.cell > last - 1) p.cell = last - 1;
  p.t = u - static_cast<float>(p.cell);
  return p;
}

// Keys (1981) cubic convolution weights, a = -1/2, for nodes -1, 0, 1, 2.
void KeysWeights(float t, float w[4]) {
  const float t2 = t * t;
  const float t3 = t2 * t;
  w[0] = 0.5f * (-t3 + 2.0f * t2 - t);
  w[1] = 0.5f * (3.0f * t3 - 5.0f * t2 + 2.0f);
  w[2] = 0.5f * (-3.0f * t3 + 4.0f * t2 + t);
  w[3] = 0.5f * (t3 - t2);
}

// The cubic along one axis as weights w[0..3] on the four consecutive table
// nodes base .. base + 3, so that every cell, edge cells included, is the
// same weighted sum of 4 (4 x 4) table values. Keys' boundary rule is linear
// in the node values, so the node beyond an end is folded into the weights
// of the nodes it is made of:
//   f[-1] = 3 f[0] - 3 f[1] + f[2],  f[n] = 3 f[n-1] - 3 f[n-2] + f[n-3].
// Needs count >= 4 (LineWeights covers shorter axes).
struct CubicStencil {
  int base;
  float w[4];
};

CubicStencil MakeCubicStencil(const AxisPosition& p, int count) {
  CubicStencil s;
  float* w = s.w;
  KeysWeights(p.t, w);
  if (p.cell == 0) {
    // Nodes -1, 0, 1, 2 -> 0, 1, 2 (and node 3 with weight 0).
    s.base = 0;
    const float g = w[0];
    w[0] = w[1] + 3.0f * g;
    w[1] = w[2] - 3.0f * g;
    w[2] = w[3] + g;
    w[3] = 0.0f;
  } else if (p.cell + 2 >= count) {
    // Nodes n-3, n-2, n-1, n -> n-3, n-2, n-1 (and n-4 with weight 0).
    s.base = count - 4;
    const float g = w[3];
    w[3] = w[2] + 3.0f * g;
    w[2] = w[1] - 3.0f * g;
    w[1] = w[0] + g;
    w[0] = 0.0f;
  } else {
    s.base = p.cell - 1;  // interior: the convolution sum itself
  }
  return s;
}

// Axes of two or three nodes: weights on every node of the line (nodes
// beyond count - 1 get weight 0); two-node lines are extended linearly,
// f[-1] = 2 f[0] - f[1], f[2] = 2 f[1] - f[0].
struct CubicStencilSmall {
  float w[3];
};

CubicStencilSmall MakeCubicStencilSmall(const AxisPosition& p, int count) {
  float k[4];
  KeysWeights(p.t, k);
  CubicStencilSmall s{};
  if (count == 2) {
    s.w[0] = k[1] + 2.0f * k[0] - k[3];
    s.w[1] = k[2] - k[0] + 2.0f * k[3];
  } else if (p.cell == 0) {
    s.w[0] = k[1] + 3.0f * k[0];
    s.w[1] = k[2] - 3.0f * k[0];
    s.w[2] = k[3] + k[0];
  } else {
    s.w[0] = k[0] + k[3];
    s.w[1] = k[1] - 3.0f * k[3];
    s.w[2] = k[2] + 3.0f * k[3];
  }
  return s;
}

// Weights of every node of an axis (a full line of kLutMaxNodes, zero where
// the cubic does not reach): lets the short-axis case share one sum.
void LineWeights(const AxisPosition& p, int count, float w[kLutMaxNodes]) {
  for (int i = 0; i < count; ++i) w[i] = 0.0f;
  if (count >= 4) {
    const CubicStencil s = MakeCubicStencil(p, count);
    for (int j = 0; j < 4; ++j) w[s.base + j] = s.w[j];
  } else {
    const CubicStencilSmall s = MakeCubicStencilSmall(p, count);
    for (int j = 0; j < count; ++j) w[j] = s.w[j];
  }
}

}  // namespace

bool IsValidAxis(const LutAxis& axis) {
  return axis.count >= 2 && axis.count <= kLutMaxNodes && std::isfinite(axis.min) &&
         std::isfinite(axis.step) && axis.step > 0.0f &&
         std::isfinite(axis.min + static_cast<float>(axis.count - 1) * axis.step);
}

float AxisMax(const LutAxis& axis) {
  return axis.min + static_cast<float>(axis.count - 1) * axis.step;
}

LutResult Evaluate(const Lut1d& t, float x, Interpolation mode) {
  const AxisPosition p = Locate(t.x, x);
  const int n = t.x.count;
  if (mode == Interpolation::kCubic) {
    if (n < 4) {
      float w[kLutMaxNodes];
      LineWeights(p, n, w);
      float sum = 0.0f;
      for (int i = 0; i < n; ++i) sum += w[i] * t.values[i];
      return LutResult{sum, p.out_of_range};
    }
    const CubicStencil s = MakeCubicStencil(p, n);
    const float* v = t.values + s.base;
    return LutResult{s.w[0] * v[0] + s.w[1] * v[1] + s.w[2] * v[2] + s.w[3] * v[3],
                     p.out_of_range};
  }
  const float v0 = t.values[p.cell];
  const float v1 = t.values[p.cell + 1];
  return LutResult{v0 + p.t * (v1 - v0), p.out_of_range};
}

LutResult Evaluate(const Lut2d& t, float x, float y, Interpolation mode) {
  const AxisPosition px = Locate(t.x, x);
  const AxisPosition py = Locate(t.y, y);
  const bool out = px.out_of_range || py.out_of_range;
  const int nx = t.x.count;
  const int ny = t.y.count;
  if (mode == Interpolation::kCubic) {
    if (nx < 4 || ny < 4) {
      // Short axes (two or three nodes): the same cubic over whole lines.
      float wx[kLutMaxNodes];
      float wy[kLutMaxNodes];
      LineWeights(px, nx, wx);
      LineWeights(py, ny, wy);
      float sum = 0.0f;
      for (int i = 0; i < nx; ++i) {
        float row = 0.0f;
        for (int j = 0; j < ny; ++j) row += wy[j] * t.values[i * ny + j];
        sum += wx[i] * row;
      }
      return LutResult{sum, out};
    }
    // Along y on each of the four rows of the x stencil, then along x, in
    // the order of the convolution sum (w[0] term first).
    const CubicStencil sx = MakeCubicStencil(px, nx);
    const CubicStencil sy = MakeCubicStencil(py, ny);
    const float* r = t.values + sx.base * ny + sy.base;
    float row[4];
    for (int k = 0; k < 4; ++k, r += ny) {
      row[k] = sy.w[0] * r[0] + sy.w[1] * r[1] + sy.w[2] * r[2] + sy.w[3] * r[3];
    }
    return LutResult{sx.w[0] * row[0] + sx.w[1] * row[1] + sx.w[2] * row[2] + sx.w[3] * row[3],
                     out};
  }
  const float* r0 = t.values + px.cell * ny;
  const float* r1 = r0 + ny;
  const float a = r0[py.cell] + py.t * (r0[py.cell + 1] - r0[py.cell]);
  const float b = r1[py.cell] + py.t * (r1[py.cell + 1] - r1[py.cell]);
  return LutResult{a + px.t * (b - a), out};
}

}  // namespace ankletune::controllers
