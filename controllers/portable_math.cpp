// Portable float atan2, sin and cos (see portable_math.h).
#include "controllers/portable_math.h"

#include <cmath>

namespace ankletune::controllers {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kHalfPi = 1.57079632679490f;
constexpr float kQuarterPi = 0.785398163397448f;
constexpr float kTanEighthPi = 0.414213562373095f;
constexpr float kTwoOverPi = 0.636619772367581f;
// pi/2 = kPio2Hi + kPio2Mid + kPio2Lo; Hi has 8 and Mid 12 significant bits.
constexpr float kPio2Hi = 1.5703125f;
constexpr float kPio2Mid = 4.838705062866211e-4f;
constexpr float kPio2Lo = -4.371138828673793e-8f;

// atan(z) - z = z^3 (a0 + a1 z^2 + a2 z^4 + a3 z^6) on |z| <= tan(pi/8).
constexpr float kAtan0 = -3.333294914e-01f;
constexpr float kAtan1 = 1.997770994e-01f;
constexpr float kAtan2 = -1.387767751e-01f;
constexpr float kAtan3 = 8.053717931e-02f;
// sin(r) - r = r^3 (s0 + s1 r^2 + s2 r^4) and
// cos(r) - 1 + r^2/2 = r^4 (c0 + c1 r^2 + c2 r^4) on |r| <= pi/4.
constexpr float kSin0 = -1.666665461e-01f;
constexpr float kSin1 = 8.332160763e-03f;
constexpr float kSin2 = -1.951528316e-04f;
constexpr float kCos0 = 4.166664568e-02f;
constexpr float kCos1 = -1.388731621e-03f;
constexpr float kCos2 = 2.443315233e-05f;

// atan(t) for t in [0, 1].
float AtanUnit(float t) {
  float base = 0.0f;
  float z = t;
  if (t > kTanEighthPi) {
    z = (t - 1.0f) / (t + 1.0f);
    base = kQuarterPi;
  }
  const float z2 = z * z;
  const float p = kAtan0 + z2 * (kAtan1 + z2 * (kAtan2 + z2 * kAtan3));
  return base + (z + z * z2 * p);
}

float SinPoly(float r) {
  const float r2 = r * r;
  return r + r * r2 * (kSin0 + r2 * (kSin1 + r2 * kSin2));
}

float CosPoly(float r) {
  const float r2 = r * r;
  return (1.0f - 0.5f * r2) + r2 * r2 * (kCos0 + r2 * (kCos1 + r2 * kCos2));
}

// x = k pi/2 + r with |r| <= pi/4 (about); returns k mod 4.
int Reduce(float x, float* r) {
  const float kf = std::floor(x * kTwoOverPi + 0.5f);  // floor is exact
  *r = ((x - kf * kPio2Hi) - kf * kPio2Mid) - kf * kPio2Lo;
  // fmod is exact (IEEE 754), so the quadrant is right for any finite kf.
  int q = static_cast<int>(std::fmod(kf, 4.0f));
  if (q < 0) q += 4;
  return q;
}

}  // namespace

float PortableAtan2(float y, float x) {
  if (std::isnan(x) || std::isnan(y)) return x + y;
  const float ax = std::fabs(x);
  const float ay = std::fabs(y);
  float a;
  if (ay == 0.0f) {
    a = 0.0f;
  } else if (std::isinf(ax) && std::isinf(ay)) {
    a = kQuarterPi;
  } else if (ay > ax) {
    a = kHalfPi - AtanUnit(ax / ay);
  } else {
    a = AtanUnit(ay / ax);
  }
  if (std::signbit(x)) a = kPi - a;
  return std::signbit(y) ? -a : a;
}

float PortableSin(float x) {
  if (!std::isfinite(x)) return x - x;
  if (std::fabs(x) <= kQuarterPi) return SinPoly(x);
  float r;
  switch (Reduce(x, &r)) {
    case 0: return SinPoly(r);
    case 1: return CosPoly(r);
    case 2: return -SinPoly(r);
    default: return -CosPoly(r);
  }
}

float PortableCos(float x) {
  if (!std::isfinite(x)) return x - x;
  if (std::fabs(x) <= kQuarterPi) return CosPoly(x);
  float r;
  switch (Reduce(x, &r)) {
    case 0: return CosPoly(r);
    case 1: return -SinPoly(r);
    case 2: return -CosPoly(r);
    default: return SinPoly(r);
  }
}

}  // namespace ankletune::controllers
