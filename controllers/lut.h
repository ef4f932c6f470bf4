// Regular-grid lookup tables as the device stores them: fixed size, float
// values, SI units, no heap. These carry the paper's three tables
// ("Control of Powered Ankle-Foot Prostheses on Compliant Terrain", Methods):
//   LUT1  moment_nm        = f(motor_position_m, ankle_angle_rad)   eq. (1)
//         (x axis = motor position, y axis = ankle angle)
//   LUT2  ankle_angle_rad  = f(motor_position_m) at M = 0  (unloaded angle q_u)
//   LUT3  motor_position_m = f(ankle_angle_rad, moment_nm)  (inverse of LUT1;
//         x axis = angle, y axis = moment)
// and the tibia controller's gait table (gait percent x normalised stride
// length -> reference ankle angle).
//
// Interpolation: kLinear is (bi)linear. kCubic is Keys' cubic convolution
// with a = -1/2 (the Catmull-Rom kernel): R. Keys, "Cubic convolution
// interpolation for digital image processing", IEEE Trans. ASSP 29(6), 1981,
// eq. (15); the boundary nodes use Keys' extrapolation f[-1] = 3 f[0] - 3 f[1]
// + f[2] (his eq. (25)), so the cubic reproduces quadratics up to the edge.
//
// Outside the axis range the input is clamped to the table edge and
// out_of_range is set; a NaN input is treated as out of range at the lower
// edge, so the value is never NaN when the table itself is finite.
//
// Example:
//   Lut1d t{};
//   t.x = LutAxis{0.0f, 0.5f, 3, 0};          // nodes 0, 0.5, 1
//   t.values[0] = 0; t.values[1] = 1; t.values[2] = 4;
//   LutResult r = Evaluate(t, 0.25f);         // r.value == 0.5f
#ifndef ANKLETUNE_CONTROLLERS_LUT_H_
#define ANKLETUNE_CONTROLLERS_LUT_H_

#include <cstdint>

namespace ankletune::controllers {

inline constexpr int kLutMaxNodes = 32;  // per axis

// Node i sits at min + i * step; count >= 2 and step > 0 for a valid axis.
// `reserved` keeps the struct free of padding (it is CRC'd byte for byte
// inside the parameter block); keep it 0.
struct LutAxis {
  float min;
  float step;
  uint16_t count;
  uint16_t reserved;
};

struct Lut1d {
  LutAxis x;
  float values[kLutMaxNodes];
};

// values[ix * y.count + iy]
struct Lut2d {
  LutAxis x;
  LutAxis y;
  float values[kLutMaxNodes * kLutMaxNodes];
};

enum class Interpolation : uint8_t { kLinear = 0, kCubic = 1 };

// Clamped to the table edge when out_of_range.
struct LutResult {
  float value;
  bool out_of_range;
};

// True when count is in [2, kLutMaxNodes], step > 0 and min, step finite.
bool IsValidAxis(const LutAxis& axis);
// Position of the last node, min + (count - 1) * step.
float AxisMax(const LutAxis& axis);
// Node coordinate i of the axis.
inline float AxisNode(const LutAxis& axis, int i) {
  return axis.min + static_cast<float>(i) * axis.step;
}

LutResult Evaluate(const Lut1d& t, float x, Interpolation mode = Interpolation::kLinear);
LutResult Evaluate(const Lut2d& t, float x, float y,
                   Interpolation mode = Interpolation::kLinear);

// Convenience accessors for filling tables (no bounds checks beyond assert
// semantics: callers pass valid indices).
inline float& At(Lut2d& t, int ix, int iy) { return t.values[ix * t.y.count + iy]; }
inline float At(const Lut2d& t, int ix, int iy) { return t.values[ix * t.y.count + iy]; }

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_LUT_H_
