// Test signals with known dynamics for the stability-measure tests.
//
// Lorenz: σ = 10, ρ = 28, β = 8/3 integrated by classical RK4 at dt = 0.01;
// its largest Lyapunov exponent is 0.906 per time unit (Wolf et al. 1985).
// Gait-like: a limit cycle made of stride-frequency harmonics whose stride
// durations vary from stride to stride, plus small measurement noise, sampled
// at a fixed number of samples per stride (a stable orbit: λ_L ≈ 0).
#pragma once

#include <array>
#include <cmath>
#include <random>
#include <vector>

namespace ankletune::gait::testing {

inline std::vector<double> LorenzX(size_t n, size_t transient, double dt = 0.01) {
  auto f = [](const std::array<double, 3>& s) {
    return std::array<double, 3>{10.0 * (s[1] - s[0]), s[0] * (28.0 - s[2]) - s[1],
                                 s[0] * s[1] - 8.0 / 3.0 * s[2]};
  };
  std::array<double, 3> s{1.0, 1.0, 1.0};
  std::vector<double> out;
  out.reserve(n);
  for (size_t step = 0; step < n + transient; ++step) {
    if (step >= transient) out.push_back(s[0]);
    auto add = [](const std::array<double, 3>& a, const std::array<double, 3>& b, double h) {
      return std::array<double, 3>{a[0] + h * b[0], a[1] + h * b[1], a[2] + h * b[2]};
    };
    const auto k1 = f(s);
    const auto k2 = f(add(s, k1, dt / 2));
    const auto k3 = f(add(s, k2, dt / 2));
    const auto k4 = f(add(s, k3, dt));
    for (int i = 0; i < 3; ++i) s[i] += dt / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  }
  return out;
}

// One velocity direction of a walker: `harmonics` amplitudes a_h of
// sin(2π h φ + phase_h), φ the stride phase. Each stride's duration is drawn
// around 1 (relative SD stride_sd) and time-normalised back to
// samples_per_stride samples, as the pipeline does; `noise` is additive.
inline std::vector<double> GaitLikeVelocity(size_t n_strides, size_t samples_per_stride,
                                            const std::vector<double>& harmonics,
                                            double stride_sd, double noise_sd,
                                            unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> stride(0.0, stride_sd), noise(0.0, noise_sd);
  std::vector<double> out;
  out.reserve(n_strides * samples_per_stride);
  // Stride-to-stride variability of the shape: each harmonic's amplitude
  // wanders a little, the cycle stays the same orbit on average.
  std::vector<double> wobble(harmonics.size(), 0.0);
  for (size_t k = 0; k < n_strides; ++k) {
    const double scale = 1.0 + stride(rng);
    for (auto& w : wobble) w = 0.7 * w + stride(rng);
    for (size_t i = 0; i < samples_per_stride; ++i) {
      const double phi = static_cast<double>(i) / static_cast<double>(samples_per_stride);
      double v = 0.0;
      for (size_t h = 0; h < harmonics.size(); ++h) {
        v += harmonics[h] * (1.0 + wobble[h]) * scale *
             std::sin(2.0 * M_PI * static_cast<double>(h + 1) * phi + 0.7 * static_cast<double>(h));
      }
      out.push_back(v + noise(rng));
    }
  }
  return out;
}

}  // namespace ankletune::gait::testing
