// Tibia controller: phase-plane gait percent, gait LUT, moment feedback and
// the stride-length blend (see tibia_controller.h).
#include "controllers/tibia_controller.h"

#include <cmath>
#include <initializer_list>

#include "controllers/portable_math.h"

namespace ankletune::controllers {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.28318530717959f;
constexpr float kDegToRad = kPi / 180.0f;

// Weight of a first-order low-pass step, h / (tau + h): stable for any h.
float LowPassWeight(float period_s, float tau_s) { return period_s / (tau_s + period_s); }

bool Finite(std::initializer_list<float> values) {
  for (float v : values) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Key points (gait percent, angle deg) of the reference ankle angle at
// L_n = 1 over one stride, heel strike at 0 %: loading plantarflexion,
// stance dorsiflexion, push-off, swing return. Periodic (100 % == 0 %).
struct KeyPoint {
  float percent;
  float angle_deg;
};
constexpr KeyPoint kGaitKeyPoints[] = {{0.0f, -3.0f},  {10.0f, -6.0f},  {45.0f, 10.0f},
                                       {62.0f, -15.0f}, {75.0f, -4.0f},  {90.0f, -1.0f},
                                       {100.0f, -3.0f}};

// Cosine-eased interpolation between key points (zero slope at each), so
// the reference is smooth and stays between neighbouring key values.
float GaitProfileDeg(float percent) {
  constexpr int n = sizeof(kGaitKeyPoints) / sizeof(kGaitKeyPoints[0]);
  for (int i = 0; i + 1 < n; ++i) {
    const KeyPoint a = kGaitKeyPoints[i];
    const KeyPoint b = kGaitKeyPoints[i + 1];
    if (percent <= b.percent) {
      const float s = (percent - a.percent) / (b.percent - a.percent);
      return a.angle_deg + (b.angle_deg - a.angle_deg) * 0.5f * (1.0f - std::cos(kPi * s));
    }
  }
  return kGaitKeyPoints[n - 1].angle_deg;
}

}  // namespace

bool IsValidTibiaConfig(const TibiaConfig& c) {
  if (!Finite({c.gyro_drift_time_constant_s, c.amplitude_time_constant_s, c.phase_offset_rad,
               c.leg_length_m, c.ssp_stride_length_m, c.moment_feedback_gain_m_per_nm,
               c.min_angle_amplitude_rad, c.min_rate_amplitude_rad_per_s,
               c.standstill_gyro_rad_per_s, c.standstill_time_s, c.swing_start_percent,
               c.swing_end_percent})) {
    return false;
  }
  return c.gyro_drift_time_constant_s > 0.0f && c.amplitude_time_constant_s > 0.0f &&
         std::fabs(c.phase_offset_rad) <= kTwoPi && c.leg_length_m > 0.2f &&
         c.leg_length_m < 1.5f && c.ssp_stride_length_m > 0.1f && c.ssp_stride_length_m < 3.0f &&
         std::fabs(c.moment_feedback_gain_m_per_nm) <= 1.0e-4f &&
         c.min_angle_amplitude_rad > 0.0f && c.min_rate_amplitude_rad_per_s > 0.0f &&
         c.standstill_gyro_rad_per_s >= 0.0f && c.standstill_time_s > 0.0f &&
         c.swing_start_percent >= 0.0f && c.swing_start_percent < c.swing_end_percent &&
         c.swing_end_percent <= 100.0f;
}

void FillDefaultGaitLut(Lut2d* lut) {
  *lut = Lut2d{};
  lut->x = LutAxis{0.0f, kGaitLutPercentMax / static_cast<float>(kLutMaxNodes - 1),
                   static_cast<uint16_t>(kLutMaxNodes), 0};
  lut->y = LutAxis{0.0f, kGaitLutStrideMax / static_cast<float>(kLutMaxNodes - 1),
                   static_cast<uint16_t>(kLutMaxNodes), 0};
  for (int ix = 0; ix < lut->x.count; ++ix) {
    const float profile_rad = GaitProfileDeg(AxisNode(lut->x, ix)) * kDegToRad;
    for (int iy = 0; iy < lut->y.count; ++iy) {
      // Slower, shorter strides use smaller excursions.
      const float scale = 0.3f + 0.7f * AxisNode(lut->y, iy);
      At(*lut, ix, iy) = scale * profile_rad;
    }
  }
}

TibiaOutput TibiaController::Step(const TibiaConfig& c, const TibiaTables& tables,
                                  float w_raw_rad_per_s, float moment_nm, float period_s) {
  TibiaState& s = state_;
  // Drift removal: the gyro bias is its slow mean (a walking tibia turns
  // back and forth, so its mean rate is zero); the tibia angle is the leaky
  // integral of the de-biased rate minus its own slow mean.
  const float wd = LowPassWeight(period_s, c.gyro_drift_time_constant_s);
  s.gyro_bias_rad_per_s += (w_raw_rad_per_s - s.gyro_bias_rad_per_s) * wd;
  const float w_rad_per_s = w_raw_rad_per_s - s.gyro_bias_rad_per_s;
  const float leak = c.gyro_drift_time_constant_s / (c.gyro_drift_time_constant_s + period_s);
  s.integrated_angle_rad = leak * (s.integrated_angle_rad + w_rad_per_s * period_s);
  s.drift_rad += (s.integrated_angle_rad - s.drift_rad) * wd;
  s.tibia_angle_rad = s.integrated_angle_rad - s.drift_rad;

  const float wa = LowPassWeight(period_s, c.amplitude_time_constant_s);
  s.angle_power += (2.0f * s.tibia_angle_rad * s.tibia_angle_rad - s.angle_power) * wa;
  s.rate_power += (2.0f * w_rad_per_s * w_rad_per_s - s.rate_power) * wa;
  const float angle_amplitude = std::sqrt(s.angle_power);
  const float rate_amplitude = std::sqrt(s.rate_power);

  s.stride_valid = (angle_amplitude >= c.min_angle_amplitude_rad &&
                    rate_amplitude >= c.min_rate_amplitude_rad_per_s)
                       ? 1
                       : 0;
  if (s.stride_valid) {
    const float u = s.tibia_angle_rad / angle_amplitude;
    const float v = w_rad_per_s / rate_amplitude;
    float phi = PortableAtan2(v, -u) - c.phase_offset_rad;
    // Two conditional wraps suffice: atan2 is in [-pi, pi] and the offset
    // is validated to |offset| <= 2 pi.
    if (phi < 0.0f) phi += kTwoPi;
    if (phi < 0.0f) phi += kTwoPi;
    if (phi >= kTwoPi) phi -= kTwoPi;
    float percent = phi * (100.0f / kTwoPi);
    if (percent >= 100.0f) percent = 0.0f;  // float rounding at the wrap
    s.gait_percent = percent;
    const float a = angle_amplitude < 0.5f * kPi ? angle_amplitude : 0.5f * kPi;
    s.stride_length_m = 4.0f * c.leg_length_m * PortableSin(a);
    s.normalised_stride_length = s.stride_length_m / c.ssp_stride_length_m;
  } else {
    s.stride_length_m = 0.0f;
    s.normalised_stride_length = 0.0f;
  }

  if (std::fabs(w_raw_rad_per_s) < c.standstill_gyro_rad_per_s) {
    if (s.still_time_s < c.standstill_time_s) s.still_time_s += period_s;
  } else {
    s.still_time_s = 0.0f;
  }
  s.standstill = s.still_time_s >= c.standstill_time_s ? 1 : 0;
  s.in_swing = (s.stride_valid && s.gait_percent >= c.swing_start_percent &&
                s.gait_percent < c.swing_end_percent)
                   ? 1
                   : 0;

  TibiaOutput out{};
  out.gait_percent = s.gait_percent;
  out.normalised_stride_length = s.normalised_stride_length;
  const LutResult ref = Evaluate(*tables.gait_lut, s.gait_percent, s.normalised_stride_length,
                                 tables.interpolation);
  out.reference_angle_rad = ref.value;
  const LutResult xg = Evaluate(*tables.lut3, ref.value, 0.0f, tables.interpolation);
  out.reference_motor_m = xg.value;
  out.moment_command_m = xg.value + c.moment_feedback_gain_m_per_nm * moment_nm;
  const float ln = s.normalised_stride_length;
  if (ln < 1.0f) {
    out.blend_a = 0.5f * PortableCos(kPi * ln) + 0.5f;
    out.motor_position_m =
        out.blend_a * out.moment_command_m + (1.0f - out.blend_a) * out.reference_motor_m;
  } else {
    out.blend_a = 0.0f;
    out.motor_position_m = out.reference_motor_m;
  }
  // The stride axis saturates by design above kGaitLutStrideMax; only the
  // gait percent leaving the table or an angle leaving LUT3 is reported.
  out.lut_out_of_range = xg.out_of_range;
  return out;
}

}  // namespace ankletune::controllers
