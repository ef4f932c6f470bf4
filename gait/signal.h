// Small signal tools of the paper's pipeline (Methods, "Data collection"):
// moving average of the force-mat CoP (10 samples), linear resampling of the
// 65 Hz force mat to the 100 Hz motion-capture clock, first differences for
// velocities with the recording's Δt.
#pragma once

#include <cstddef>
#include <vector>

namespace ankletune::gait {

// Centred moving average over `window` samples (for an even window the
// extra sample is taken from the past, MATLAB movmean's convention); at the
// ends the window shrinks to the samples that exist. A window containing a
// NaN yields NaN (a gap is never averaged away). window >= 1.
std::vector<double> MovingAverage(const std::vector<double>& x, size_t window = 10);

// Times are compared with a tolerance tied to the rate: two instants closer
// than kSameSampleFraction of a sampling step are the same sample. Decimal
// time stamps (9.04 read from a file) and grid times (7.24 + 180/100 =
// 9.040000000000001) differ by a rounding step, which must neither move a
// sample into the next interval nor put an event one sample late.
inline constexpr double kSameSampleFraction = 1e-6;

// Tolerance of the clock t: kSameSampleFraction of its first step (0 for
// fewer than 2 samples).
double SameSampleTolerance_s(const std::vector<double>& t);

// Index of the first sample of the increasing clock t at or after `at_s`
// (a sample within SameSampleTolerance_s before it counts as at it);
// t.size() if none.
size_t FirstSampleAtOrAfter(const std::vector<double>& t, double at_s);

// Index of the first sample of t after `at_s` (a sample within
// SameSampleTolerance_s after it counts as at it, so not after): the end of
// the samples in [.., at_s]; t.size() if none.
size_t FirstSampleAfter(const std::vector<double>& t, double at_s);

// Linear interpolation of (t_in, x_in) at t_out. t_in strictly increasing;
// outside [t_in.front(), t_in.back()] the result is NaN (no extrapolation);
// a NaN neighbour gives NaN. A t_out within kSameSampleFraction of the
// interval from a recorded stamp takes that sample's value (no NaN from the
// neighbour beyond it).
std::vector<double> ResampleLinear(const std::vector<double>& t_in,
                                   const std::vector<double>& x_in,
                                   const std::vector<double>& t_out);

// dx/dt by forward differences (x[i+1]-x[i])/dt_s, the last sample repeating
// the previous difference, so the output has x.size() samples.
std::vector<double> FirstDifference(const std::vector<double>& x, double dt_s);

// Uniform time base covering [t0, t1] from integer sample indices:
// (k0 + i) / rate_hz when t0 is a sample of the rate's grid (t0·rate within
// kSameSampleFraction of the integer k0), t0 + i / rate_hz otherwise; the
// end t1 is included when within the tolerance.
std::vector<double> UniformTime(double t0_s, double t1_s, double rate_hz);

}  // namespace ankletune::gait
