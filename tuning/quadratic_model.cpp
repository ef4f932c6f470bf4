#include "tuning/quadratic_model.h"

#include <Eigen/Dense>


#include <algorithm>
#include <cmath>

namespace ankletune::tuning {
namespace {

// Basis of the model in d = u − u0: [1, d_i, ½ d_i², d_i d_j (i<j)];
// without the cross terms d_i d_j when `diagonal`; then, with `cubic`, the
// monomials d_i d_j d_k (i ≤ j ≤ k).
Eigen::VectorXd Basis(const std::vector<double>& u, const std::vector<double>& u0,
                      bool diagonal, bool cubic) {
  const int n = static_cast<int>(u.size());
  Eigen::VectorXd phi((diagonal ? QuadraticModel::DiagonalCoefficientCount(n)
                                : QuadraticModel::CoefficientCount(n)) +
                      (cubic ? QuadraticModel::CubicTermCount(n) : 0));
  int k = 0;
  phi[k++] = 1.0;
  for (int i = 0; i < n; ++i) phi[k++] = u[i] - u0[i];
  for (int i = 0; i < n; ++i) {
    for (int j = i; j < n; ++j) {
      if (diagonal && i != j) continue;
      const double di = u[i] - u0[i], dj = u[j] - u0[j];
      phi[k++] = (i == j) ? 0.5 * di * di : di * dj;
    }
  }
  if (cubic) {
    for (int i = 0; i < n; ++i) {
      for (int j = i; j < n; ++j) {
        for (int l = j; l < n; ++l) phi[k++] = (u[i] - u0[i]) * (u[j] - u0[j]) * (u[l] - u0[l]);
      }
    }
  }
  return phi;
}

}  // namespace

bool QuadraticModel::Fit(const std::vector<std::vector<double>>& points,
                         const std::vector<double>& values, const std::vector<double>& center,
                         double radius, double ridge, Terms terms,
                         double cubic_ridge) {
  n_ = static_cast<int>(center.size());
  center_ = center;
  // Too few points for the cross terms: the Hessian is modelled diagonal
  // until there are (the first design holds 1 + 2n points).
  const bool cubic = terms == Terms::kCubic;
  const bool diagonal =
      terms == Terms::kDiagonal || static_cast<int>(points.size()) < CoefficientCount(n_);
  if (diagonal && cubic) return false;
  cubic_ = cubic;
  terms_ = terms;
  const int p = (diagonal ? DiagonalCoefficientCount(n_) : CoefficientCount(n_)) +
                (cubic ? CubicTermCount(n_) : 0);
  if (static_cast<int>(points.size()) < p || points.size() != values.size() || !(radius > 0)) {
    return false;
  }
  const int m = static_cast<int>(points.size());
  // The kernel never gets narrower than kMinBandwidth: near the optimum the
  // trust region shrinks, but a narrow kernel would fit the noise.
  constexpr double kMinBandwidth = 0.2;
  const double bandwidth = std::max(2.0 * radius, kMinBandwidth);
  Eigen::MatrixXd a(m, p);
  Eigen::VectorXd b(m), w(m);
  for (int i = 0; i < m; ++i) {
    double dist2 = 0.0;
    for (int j = 0; j < n_; ++j) dist2 += std::pow(points[i][j] - center[j], 2);
    w[i] = std::exp(-0.5 * dist2 / std::pow(bandwidth, 2));
    a.row(i) = Basis(points[i], center, diagonal, cubic).transpose();
    b[i] = values[i];
  }
  // Scale the columns so the ridge term treats every coefficient alike.
  const Eigen::MatrixXd wa = w.cwiseSqrt().asDiagonal() * a;
  const Eigen::VectorXd wb = w.cwiseSqrt().asDiagonal() * b;
  Eigen::VectorXd scale = wa.colwise().norm().transpose();
  for (int j = 0; j < p; ++j) scale[j] = scale[j] > 0 ? scale[j] : 1.0;
  const Eigen::MatrixXd as = wa * scale.cwiseInverse().asDiagonal();
  Eigen::MatrixXd normal = as.transpose() * as;
  normal.diagonal().array() += ridge;
  if (cubic) {
    for (int j = p - CubicTermCount(n_); j < p; ++j) normal(j, j) += cubic_ridge;
  }
  Eigen::LDLT<Eigen::MatrixXd> ldlt(normal);
  if (ldlt.info() != Eigen::Success) return false;
  const Eigen::VectorXd coef_scaled = ldlt.solve(as.transpose() * wb);
  if (!coef_scaled.allFinite()) return false;
  // Rank check: a singular design gives a huge condition estimate.
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(as);
  const auto& sv = svd.singularValues();
  if (sv[sv.size() - 1] < 1e-9 * sv[0]) return false;
  const Eigen::VectorXd coef = coef_scaled.cwiseQuotient(scale);

  int k = 0;
  c_ = coef[k++];
  g_.assign(n_, 0.0);
  for (int i = 0; i < n_; ++i) g_[i] = coef[k++];
  h_.assign(static_cast<size_t>(n_) * n_, 0.0);
  for (int i = 0; i < n_; ++i) {
    for (int j = i; j < n_; ++j) {
      if (diagonal && i != j) continue;
      h_[i * n_ + j] = coef[k];
      h_[j * n_ + i] = coef[k];
      ++k;
    }
  }
  t_.clear();
  if (cubic) {
    for (int i = 0; i < n_; ++i) {
      for (int j = i; j < n_; ++j) {
        for (int l = j; l < n_; ++l) t_.push_back({i, j, l, coef[k++]});
      }
    }
  }
  const Eigen::VectorXd r = wa * coef - wb;
  residual_rms_ = std::sqrt(r.squaredNorm() / std::max(1e-300, w.sum()));
  // Covariance of the scaled coefficients under independent noise of the
  // residual variance (the kernel weights are not inverse variances: the
  // sandwich N⁻¹ Aᵀ W² A N⁻¹, N the ridged normal matrix), for
  // DifferenceStandardError.
  {
    const Eigen::MatrixXd n_inv = ldlt.solve(Eigen::MatrixXd::Identity(p, p));
    const Eigen::MatrixXd meat = as.transpose() * w.asDiagonal() * as;
    const Eigen::MatrixXd cov = residual_rms_ * residual_rms_ * (n_inv * meat * n_inv);
    covariance_.resize(static_cast<size_t>(p) * p);
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        covariance_.data(), p, p) = cov;
    scale_.assign(scale.data(), scale.data() + p);
    diagonal_ = diagonal;
  }
  // Schwarz's criterion with the kernel's effective number of points
  // (Σw)² / Σw² (Kish): the residual variance pays for every coefficient.
  const double n_eff = w.sum() * w.sum() / std::max(1e-300, w.squaredNorm());
  information_criterion_ = n_eff * std::log(std::max(1e-300, residual_rms_ * residual_rms_)) +
                           p * std::log(n_eff);
  return true;
}

double QuadraticModel::DifferenceStandardError(const std::vector<double>& a,
                                               const std::vector<double>& b) const {
  const int p = static_cast<int>(scale_.size());
  const Eigen::VectorXd d =
      (Basis(a, center_, diagonal_, cubic_) - Basis(b, center_, diagonal_, cubic_))
          .cwiseQuotient(Eigen::Map<const Eigen::VectorXd>(scale_.data(), p));
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>
      cov(covariance_.data(), p, p);
  return std::sqrt(std::max(0.0, d.dot(cov * d)));
}

const char* QuadraticModel::terms_name() const {
  switch (terms_) {
    case Terms::kDiagonal: return "diagonal";
    case Terms::kCubic: return "cubic";
    case Terms::kQuadratic: break;
  }
  return "quadratic";
}

double QuadraticModel::Value(const std::vector<double>& u) const {
  double v = c_;
  for (int i = 0; i < n_; ++i) {
    const double di = u[i] - center_[i];
    v += g_[i] * di;
    for (int j = 0; j < n_; ++j) v += 0.5 * di * h_[i * n_ + j] * (u[j] - center_[j]);
  }
  for (const Cubic& c : t_) {
    v += c.coef * (u[c.i] - center_[c.i]) * (u[c.j] - center_[c.j]) * (u[c.k] - center_[c.k]);
  }
  return v;
}

std::vector<double> QuadraticModel::Gradient(const std::vector<double>& u) const {
  std::vector<double> grad(g_);
  for (int i = 0; i < n_; ++i) {
    for (int j = 0; j < n_; ++j) grad[i] += h_[i * n_ + j] * (u[j] - center_[j]);
  }
  for (const Cubic& c : t_) {
    const double di = u[c.i] - center_[c.i], dj = u[c.j] - center_[c.j],
                 dk = u[c.k] - center_[c.k];
    grad[c.i] += c.coef * dj * dk;
    grad[c.j] += c.coef * di * dk;
    grad[c.k] += c.coef * di * dj;
  }
  return grad;
}

}  // namespace ankletune::tuning
