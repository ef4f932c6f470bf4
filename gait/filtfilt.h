// Zero-phase (forward-backward) IIR filtering with scipy.signal.filtfilt's
// default edge handling, so results compare to what most users run:
//   - odd extension of padlen = 3·max(len(a), len(b)) samples at each end
//     (x_pad = 2·x[0] - x[padlen..1], ..., 2·x[n-1] - x[n-2..n-1-padlen]),
//   - each pass starts from the filter's steady state for a unit step
//     (scipy.signal.lfilter_zi) scaled by the first sample of that pass,
//   - direct form II transposed (scipy.signal.lfilter).
// Agreement with scipy is to 1e-9 relative (tests/gait/filtfilt_test.cpp).
//
//   std::vector<double> y = LowPass(4, 5.0, 100.0, x);   // 4th order, 5 Hz
#pragma once

#include <vector>

#include "gait/butterworth.h"

namespace ankletune::gait {

// One forward pass (scipy.signal.lfilter) from initial state `zi`
// (size max(len a, len b) - 1; empty = zeros). Coefficients are normalised
// by a[0].
std::vector<double> LFilter(const IirCoefficients& c, const std::vector<double>& x,
                            const std::vector<double>& zi = {});

// Steady-state initial conditions for a unit step (scipy.signal.lfilter_zi).
std::vector<double> LFilterZi(const IirCoefficients& c);

// Zero-phase filtering. x.size() must exceed padlen; throws
// std::invalid_argument naming both sizes otherwise. NaNs propagate (use
// FiltFiltFinite for series with gaps).
std::vector<double> FiltFilt(const IirCoefficients& c, const std::vector<double>& x);

// FiltFilt applied separately to each run of finite samples; runs too short
// to pad (<= padlen samples) are left NaN so a gap never borrows data.
std::vector<double> FiltFiltFinite(const IirCoefficients& c, const std::vector<double>& x);

// Butterworth low-pass + FiltFiltFinite in one call.
std::vector<double> LowPass(int order, double cutoff_hz, double sample_rate_hz,
                            const std::vector<double>& x);

}  // namespace ankletune::gait
