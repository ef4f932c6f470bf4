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

struct LineFit {
  double slope = 0.0;
  double intercept = 0.0;  // y at x = 0
};

// Least-squares line y ≈ intercept + slope · x (both the same length ≥ 2, x
// not all equal). Throws InputError otherwise.
LineFit LeastSquaresLine(const std::vector<double>& x, const std::vector<double>& y);

// LeastSquaresLine(x, y).slope.
double LeastSquaresSlope(const std::vector<double>& x, const std::vector<double>& y);

}  // namespace ankletune::gait
