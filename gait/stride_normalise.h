// Time normalisation of a series to a fixed number of samples per stride.
//
// The paper (Methods, "Maximum Lyapunov Exponents", after Bruijn et al. 2009
// and Raffalt et al. 2019) normalises the CoM velocity to 150 strides ×
// 100 samples: each stride [s_k, s_{k+1}) between consecutive ipsilateral
// foot strikes is resampled linearly at s_k + (s_{k+1} − s_k)·j/N,
// j = 0 … N − 1, so stride k occupies samples kN … kN + N − 1 and the end of
// one stride is the start of the next. NaN where the source is NaN.
#pragma once

#include <cstddef>
#include <vector>

#include "gait/cycles.h"

namespace ankletune::gait {

// `boundaries_s` holds K + 1 increasing foot-strike times for K strides,
// inside [time_s.front(), time_s.back()]. Throws datasets::InputError
// otherwise.
std::vector<double> NormaliseStrides(const std::vector<double>& time_s, const std::vector<double>& x,
                                     const std::vector<double>& boundaries_s,
                                     size_t samples_per_stride);

// Boundaries of the longest run of consecutive kept strides (each starting
// where the previous ended); the last run wins a tie, being furthest from
// the start-up transient. Empty if no stride is kept.
std::vector<double> LongestContiguousRun(const std::vector<Stride>& strides);

}  // namespace ankletune::gait
