// Second-order Butterworth low-pass by the bilinear transform (cut-off
// prewarped), the gait pipeline's 5 Hz filter: the belt deflection as the
// lab reads it, and the force-plate forces of the gait checks (run forward
// and backward for zero phase).
#pragma once

#include <cmath>
#include <vector>

namespace ankletune::sim {

class ButterworthLowPass {
 public:
  ButterworthLowPass(double cutoff_hz, double rate_hz) {
    const double k = std::tan(3.14159265358979323846 * cutoff_hz / rate_hz);
    const double norm = 1.0 / (1.0 + std::sqrt(2.0) * k + k * k);
    b0_ = k * k * norm;
    a1_ = 2.0 * (k * k - 1.0) * norm;
    a2_ = (1.0 - std::sqrt(2.0) * k + k * k) * norm;
  }
  void Reset(double x) { x1_ = x2_ = y1_ = y2_ = x; }
  double Step(double x) {
    const double y = b0_ * (x + 2.0 * x1_ + x2_) - a1_ * y1_ - a2_ * y2_;
    x2_ = x1_; x1_ = x;
    y2_ = y1_; y1_ = y;
    return y;
  }

 private:
  double b0_ = 0.0, a1_ = 0.0, a2_ = 0.0;
  double x1_ = 0.0, x2_ = 0.0, y1_ = 0.0, y2_ = 0.0;
};

// Zero-phase (forward-backward) filtering of a whole series.
inline std::vector<double> FilterZeroPhase(const std::vector<double>& x, double cutoff_hz,
                                           double rate_hz) {
  std::vector<double> y(x.size());
  if (x.empty()) return y;
  ButterworthLowPass f(cutoff_hz, rate_hz);
  f.Reset(x.front());
  for (size_t i = 0; i < x.size(); ++i) y[i] = f.Step(x[i]);
  f.Reset(y.back());
  for (size_t i = x.size(); i-- > 0;) y[i] = f.Step(y[i]);
  return y;
}

}  // namespace ankletune::sim
