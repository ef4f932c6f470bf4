// Forward-backward filtering with scipy.signal.filtfilt's defaults
// (see filtfilt.h for the padding and initial-condition rules).
#include "gait/filtfilt.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ankletune::gait {
namespace {

// b and a padded to a common length n and divided by a[0].
void Normalised(const IirCoefficients& c, std::vector<double>* b, std::vector<double>* a) {
  if (c.a.empty() || c.b.empty() || c.a[0] == 0.0) {
    throw std::invalid_argument("IIR filter: empty coefficients or a[0] == 0");
  }
  const size_t n = std::max(c.a.size(), c.b.size());
  b->assign(n, 0.0);
  a->assign(n, 0.0);
  for (size_t i = 0; i < c.b.size(); ++i) (*b)[i] = c.b[i] / c.a[0];
  for (size_t i = 0; i < c.a.size(); ++i) (*a)[i] = c.a[i] / c.a[0];
}

size_t PadLength(const IirCoefficients& c) { return 3 * std::max(c.a.size(), c.b.size()); }

}  // namespace

std::vector<double> LFilter(const IirCoefficients& c, const std::vector<double>& x,
                            const std::vector<double>& zi) {
  std::vector<double> b, a;
  Normalised(c, &b, &a);
  const size_t order = b.size() - 1;
  std::vector<double> z(order, 0.0);
  if (!zi.empty()) {
    if (zi.size() != order) throw std::invalid_argument("LFilter: zi has the wrong size");
    z = zi;
  }
  std::vector<double> y(x.size());
  for (size_t n = 0; n < x.size(); ++n) {
    const double xn = x[n];
    const double yn = (order > 0 ? z[0] : 0.0) + b[0] * xn;
    for (size_t i = 0; i + 1 < order; ++i) z[i] = z[i + 1] + b[i + 1] * xn - a[i + 1] * yn;
    if (order > 0) z[order - 1] = b[order] * xn - a[order] * yn;
    y[n] = yn;
  }
  return y;
}

std::vector<double> LFilterZi(const IirCoefficients& c) {
  std::vector<double> b, a;
  Normalised(c, &b, &a);
  const size_t m = b.size() - 1;
  if (m == 0) return {};
  // Steady state of the transposed direct form for a unit step: solve
  // (I - A) zi = B with A the transposed companion matrix of a and
  // B = b[1:] - a[1:]·b[0].
  Eigen::MatrixXd i_minus_a = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(m),
                                                        static_cast<Eigen::Index>(m));
  Eigen::VectorXd rhs(static_cast<Eigen::Index>(m));
  for (size_t i = 0; i < m; ++i) {
    const auto ii = static_cast<Eigen::Index>(i);
    i_minus_a(ii, 0) += a[i + 1];  // companion first row -a[1:], transposed to first column
    if (i + 1 < m) i_minus_a(ii, ii + 1) -= 1.0;
    rhs(ii) = b[i + 1] - a[i + 1] * b[0];
  }
  const Eigen::VectorXd zi = i_minus_a.partialPivLu().solve(rhs);
  return std::vector<double>(zi.data(), zi.data() + zi.size());
}

std::vector<double> FiltFilt(const IirCoefficients& c, const std::vector<double>& x) {
  const size_t edge = PadLength(c);
  if (x.size() <= edge) {
    std::ostringstream m;
    m << "FiltFilt: signal has " << x.size() << " samples; the filter needs more than "
      << edge << " (padlen = 3·max(len a, len b))";
    throw std::invalid_argument(m.str());
  }
  const size_t n = x.size();
  std::vector<double> ext(n + 2 * edge);
  for (size_t i = 0; i < edge; ++i) ext[i] = 2.0 * x[0] - x[edge - i];
  std::copy(x.begin(), x.end(), ext.begin() + static_cast<std::ptrdiff_t>(edge));
  for (size_t i = 0; i < edge; ++i) ext[edge + n + i] = 2.0 * x[n - 1] - x[n - 2 - i];

  const std::vector<double> zi = LFilterZi(c);
  std::vector<double> z0(zi.size());
  for (size_t i = 0; i < zi.size(); ++i) z0[i] = zi[i] * ext.front();
  std::vector<double> y = LFilter(c, ext, z0);
  std::reverse(y.begin(), y.end());
  for (size_t i = 0; i < zi.size(); ++i) z0[i] = zi[i] * y.front();
  y = LFilter(c, y, z0);
  std::reverse(y.begin(), y.end());
  return std::vector<double>(y.begin() + static_cast<std::ptrdiff_t>(edge),
                             y.begin() + static_cast<std::ptrdiff_t>(edge + n));
}

std::vector<double> FiltFiltFinite(const IirCoefficients& c, const std::vector<double>& x) {
  const size_t edge = PadLength(c);
  std::vector<double> y(x.size(), std::nan(""));
  size_t i = 0;
  while (i < x.size()) {
    if (!std::isfinite(x[i])) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j < x.size() && std::isfinite(x[j])) ++j;
    if (j - i > edge) {
      const std::vector<double> run(x.begin() + static_cast<std::ptrdiff_t>(i),
                                    x.begin() + static_cast<std::ptrdiff_t>(j));
      const std::vector<double> f = FiltFilt(c, run);
      std::copy(f.begin(), f.end(), y.begin() + static_cast<std::ptrdiff_t>(i));
    }
    i = j;
  }
  return y;
}

std::vector<double> LowPass(int order, double cutoff_hz, double sample_rate_hz,
                            const std::vector<double>& x) {
  return FiltFiltFinite(ButterworthLowPass(order, cutoff_hz, sample_rate_hz), x);
}

}  // namespace ankletune::gait
