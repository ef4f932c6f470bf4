#include "gait/statistics.h"

#include <cmath>
#include <string>

#include "datasets/input_error.h"

namespace ankletune::gait {

using datasets::InputError;

MeanSd ComputeMeanSd(const std::vector<double>& values, const char* what) {
  if (values.empty()) throw InputError(std::string(what) + ": no values to average");
  double sum = 0.0;
  for (size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      throw InputError(std::string(what) + ": value " + std::to_string(i) +
                       " is not finite (" + std::to_string(values[i]) + ")");
    }
    sum += values[i];
  }
  MeanSd out;
  out.n = values.size();
  out.mean = sum / static_cast<double>(out.n);
  if (out.n > 1) {
    // Two-pass sum of squares: exact enough for the small tables we fill.
    double ss = 0.0;
    for (double v : values) ss += (v - out.mean) * (v - out.mean);
    out.sd = std::sqrt(ss / static_cast<double>(out.n - 1));
  }
  return out;
}

LineFit LeastSquaresLine(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size() || x.size() < 2) {
    throw InputError("least-squares slope: need ≥ 2 paired points, got " +
                     std::to_string(x.size()) + " x and " + std::to_string(y.size()) + " y");
  }
  const double n = static_cast<double>(x.size());
  double mx = 0.0, my = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxy = 0.0, sxx = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
  }
  if (!(sxx > 0.0)) throw InputError("least-squares slope: all x values are equal");
  LineFit fit;
  fit.slope = sxy / sxx;
  fit.intercept = my - fit.slope * mx;
  return fit;
}

double LeastSquaresSlope(const std::vector<double>& x, const std::vector<double>& y) {
  return LeastSquaresLine(x, y).slope;
}

}  // namespace ankletune::gait
