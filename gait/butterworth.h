// Digital Butterworth low-pass design, the same coefficients as
// scipy.signal.butter(order, cutoff_hz / (rate_hz / 2)).
//
//   IirCoefficients c = ButterworthLowPass(4, 5.0, 100.0);  // kinematics filter
//   // c.b, c.a: numerator / denominator in z^-1, a[0] == 1, size order + 1.
//
// Method (Butterworth 1930; the textbook analog-prototype route): analog
// prototype poles p_k = -exp(i·π·m/(2N)), m = -N+1, -N+3, ..., N-1, no zeros,
// frequency pre-warped to ω = 2·fs·tan(π·Wn/2) with fs = 2 (scipy's normalised
// convention), bilinear transform z = (2fs + s)/(2fs - s) (N zeros at z = -1),
// gain chosen so that the z-domain gain matches the analog one, and the
// zeros/poles expanded to polynomials. The paper's filters (Methods):
// kinematics 4th order 5 Hz, prosthesis angle/moment 2nd order 5 Hz, CoM for
// Lyapunov exponents 2nd order 10 Hz.
#pragma once

#include <vector>

namespace ankletune::gait {

struct IirCoefficients {
  std::vector<double> b;  // numerator, z^0 first
  std::vector<double> a;  // denominator, z^0 first, a[0] = 1
};

// order >= 1; 0 < cutoff_hz < rate_hz / 2. Throws std::invalid_argument with
// the offending values otherwise.
IirCoefficients ButterworthLowPass(int order, double cutoff_hz, double sample_rate_hz);

}  // namespace ankletune::gait
