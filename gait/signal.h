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

// Linear interpolation of (t_in, x_in) at t_out. t_in strictly increasing;
// outside [t_in.front(), t_in.back()] the result is NaN (no extrapolation);
// a NaN neighbour gives NaN.
std::vector<double> ResampleLinear(const std::vector<double>& t_in,
                                   const std::vector<double>& x_in,
                                   const std::vector<double>& t_out);

// dx/dt by forward differences (x[i+1]-x[i])/dt_s, the last sample repeating
// the previous difference, so the output has x.size() samples.
std::vector<double> FirstDifference(const std::vector<double>& x, double dt_s);

// Uniform time base t0 + i/rate_hz covering [t0, t1].
std::vector<double> UniformTime(double t0_s, double t1_s, double rate_hz);

}  // namespace ankletune::gait
