// Time normalisation of a series of K strides to K·N samples.
//
// The paper (Methods, "Maximum Lyapunov Exponents", after Bruijn et al. 2009
// and Raffalt et al. 2019) normalises the CoM velocity "to a fixed number of
// 150 strides and a fixed number of 15000 data points": the whole span of
// the strides is resampled uniformly, so one stride is N = 100 samples on
// average and each stride keeps its own duration relative to the others
// (NormaliseRun). Raffalt et al. tell this apart from normalising every gait
// cycle to N samples (NormaliseStrides), which puts every foot strike on a
// multiple of N and so removes the stride-time fluctuations, the drift in
// phase that makes neighbouring trajectories separate over several strides
// (λ_L); the two give different delays and exponents.
//
//   NormaliseRun:     t_j = s_0 + (s_K − s_0)·j/(K·N),       j = 0 … K·N − 1
//   NormaliseStrides: t_{kN+j} = s_k + (s_{k+1} − s_k)·j/N,  j = 0 … N − 1
//
// with s_0 … s_K the consecutive ipsilateral foot strikes; x is read at t by
// linear interpolation, NaN where the source is NaN.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "gait/cycles.h"

namespace ankletune::gait {

// kRun: the run of strides resampled uniformly (NormaliseRun, the paper's;
// "run" in analysis.json); kPerStride: every stride to N points
// (NormaliseStrides; "stride").
enum class TimeNormalisation { kRun, kPerStride };
const char* TimeNormalisationName(TimeNormalisation n);
// "run" / "stride"; anything else throws datasets::InputError
// "<where>: '<name>' is neither 'run' nor 'stride'".
TimeNormalisation ParseTimeNormalisation(const std::string& name, const std::string& where);

// Both: `boundaries_s` holds K + 1 increasing foot-strike times for K strides,
// inside [time_s.front(), time_s.back()]. Throws datasets::InputError
// otherwise.
std::vector<double> NormaliseRun(const std::vector<double>& time_s, const std::vector<double>& x,
                                 const std::vector<double>& boundaries_s, size_t samples_per_stride);

std::vector<double> NormaliseStrides(const std::vector<double>& time_s, const std::vector<double>& x,
                                     const std::vector<double>& boundaries_s,
                                     size_t samples_per_stride);

// A series already holding K strides, M samples, resampled linearly to n =
// K·N samples by the same convention as NormaliseRun: the M samples span M
// sample steps with the end point (the next stride's start) excluded, so
// output j sits at input position j·M/n and n = M returns x unchanged; past
// the last sample the last value holds. (`ankletune lyapunov --strides`.)
std::vector<double> ResampleStrideSeries(const std::vector<double>& x, size_t n);

// Boundaries of the longest run of consecutive kept strides (each starting
// where the previous ended); the last run wins a tie, being furthest from
// the start-up transient. Empty if no stride is kept.
std::vector<double> LongestContiguousRun(const std::vector<Stride>& strides);

}  // namespace ankletune::gait
