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

// The four node values around `cell` on a line of `count` values read by
// `get(i)`; nodes beyond the ends follow Keys' boundary rule
// f[-1] = 3 f[0] - 3 f[1] + f[2] (and its mirror), which needs count >= 3;
// with two nodes the line is extended linearly.
template <typename Get>
void Stencil(int cell, int count, Get get, float f[4]) {
  // Interior cells (all but the first and last): four plain reads, the
  // common case; the same values as the loop below, without its branches.
  if (cell >= 1 && cell + 2 < count) {
    f[0] = get(cell - 1);
    f[1] = get(cell);
    f[2] = get(cell + 1);
    f[3] = get(cell + 2);
    return;
  }
  for (int k = 0; k < 4; ++k) {
    const int i = cell - 1 + k;
    if (i >= 0 && i < count) {
      f[k] = get(i);
    } else if (count >= 3) {
      if (i < 0) {
        f[k] = 3.0f * get(0) - 3.0f * get(1) + get(2);
      } else {
        f[k] = 3.0f * get(count - 1) - 3.0f * get(count - 2) + get(count - 3);
      }
    } else if (i < 0) {
      f[k] = 2.0f * get(0) - get(1);
    } else {
      f[k] = 2.0f * get(count - 1) - get(count - 2);
    }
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
    float f[4];
    float w[4];
    Stencil(p.cell, n, [&t](int i) { return t.values[i]; }, f);
    KeysWeights(p.t, w);
    return LutResult{w[0] * f[0] + w[1] * f[1] + w[2] * f[2] + w[3] * f[3], p.out_of_range};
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
    float wy[4];
    float wx[4];
    KeysWeights(py.t, wy);
    KeysWeights(px.t, wx);
    if (px.cell >= 1 && px.cell + 2 < nx && py.cell >= 1 && py.cell + 2 < ny) {
      // Interior: the 4 x 4 nodes straight from the table, summed in the
      // same order as the general path below (same bits, fewer branches).
      const float* p = t.values + (px.cell - 1) * ny + (py.cell - 1);
      float row[4];
      for (int k = 0; k < 4; ++k, p += ny) {
        row[k] = wy[0] * p[0] + wy[1] * p[1] + wy[2] * p[2] + wy[3] * p[3];
      }
      return LutResult{wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3], out};
    }
    // Interpolate along y on each row the x stencil touches, then along x;
    // rows outside the table are extended with Keys' rule on the row results
    // (the cubic is separable, so the order does not matter).
    float row[4];
    auto along_y = [&](int ix) {
      float f[4];
      Stencil(py.cell, ny, [&](int iy) { return t.values[ix * ny + iy]; }, f);
      return wy[0] * f[0] + wy[1] * f[1] + wy[2] * f[2] + wy[3] * f[3];
    };
    Stencil(px.cell, nx, along_y, row);
    return LutResult{wx[0] * row[0] + wx[1] * row[1] + wx[2] * row[2] + wx[3] * row[3], out};
  }
  const float* r0 = t.values + px.cell * ny;
  const float* r1 = r0 + ny;
  const float a = r0[py.cell] + py.t * (r0[py.cell + 1] - r0[py.cell]);
  const float b = r1[py.cell] + py.t * (r1[py.cell + 1] - r1[py.cell]);
  return LutResult{a + px.t * (b - a), out};
}

}  // namespace ankletune::controllers
