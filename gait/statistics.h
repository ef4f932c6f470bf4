// Descriptive statistics the stability tables report: mean ± SD.
//
// SD is the sample standard deviation (n − 1 in the denominator), as MATLAB's
// std() that the paper's tables were computed with. Non-finite values are
// rejected, not skipped: a table must never silently average fewer numbers
// than it claims.
#pragma once

#include <cstddef>
#include <vector>

namespace ankletune::gait {

struct MeanSd {
  double mean = 0.0;
  double sd = 0.0;  // 0 when n == 1
  size_t n = 0;
};

// Throws datasets::InputError if `values` is empty or holds a NaN/inf
// (`what` names the quantity in the message).
MeanSd ComputeMeanSd(const std::vector<double>& values, const char* what);

// Least-squares slope of y against x (both the same length ≥ 2, x not all
// equal). Throws InputError otherwise.
double LeastSquaresSlope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace ankletune::gait
