// Butterworth low-pass design by analog prototype + bilinear transform, in
// scipy.signal.butter's normalisation (see butterworth.h).
#include "gait/butterworth.h"

#include <cmath>
#include <complex>
#include <sstream>
#include <stdexcept>

namespace ankletune::gait {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Coefficients of prod_k (z - r_k), highest power first.
std::vector<std::complex<double>> PolyFromRoots(const std::vector<std::complex<double>>& roots) {
  std::vector<std::complex<double>> c{1.0};
  for (const auto& r : roots) {
    std::vector<std::complex<double>> next(c.size() + 1, 0.0);
    for (size_t i = 0; i < c.size(); ++i) {
      next[i] += c[i];
      next[i + 1] -= r * c[i];
    }
    c = std::move(next);
  }
  return c;
}

}  // namespace

IirCoefficients ButterworthLowPass(int order, double cutoff_hz, double sample_rate_hz) {
  const double nyquist_hz = 0.5 * sample_rate_hz;
  if (order < 1 || !(sample_rate_hz > 0.0) || !(cutoff_hz > 0.0) || !(cutoff_hz < nyquist_hz)) {
    std::ostringstream m;
    m << "ButterworthLowPass: order " << order << ", cutoff " << cutoff_hz
      << " Hz, rate " << sample_rate_hz << " Hz; expected order >= 1 and "
      << "0 < cutoff < rate/2";
    throw std::invalid_argument(m.str());
  }
  const double wn = cutoff_hz / nyquist_hz;
  // scipy designs digital filters with fs = 2 (Nyquist = 1).
  const double fs = 2.0;
  const double warped = 2.0 * fs * std::tan(kPi * wn / fs);
  const double fs2 = 2.0 * fs;

  std::vector<std::complex<double>> poles_z;
  std::complex<double> analog_prod = 1.0;  // prod(fs2 - p)
  for (int m = -order + 1; m < order; m += 2) {
    const std::complex<double> p =
        -std::exp(std::complex<double>(0.0, kPi * m / (2.0 * order))) * warped;
    poles_z.push_back((fs2 + p) / (fs2 - p));
    analog_prod *= (fs2 - p);
  }
  // Analog gain after the frequency shift is warped^order; the bilinear
  // transform divides by prod(fs2 - p) (no finite zeros).
  const double k = std::pow(warped, order) * std::real(1.0 / analog_prod);
  const std::vector<std::complex<double>> zeros_z(static_cast<size_t>(order), -1.0);

  const auto b = PolyFromRoots(zeros_z);
  const auto a = PolyFromRoots(poles_z);
  IirCoefficients c;
  for (const auto& v : b) c.b.push_back(k * v.real());
  for (const auto& v : a) c.a.push_back(v.real());
  return c;
}

}  // namespace ankletune::gait
