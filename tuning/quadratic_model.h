// A local quadratic response surface fitted to noisy evaluations.
//
//   m(u) = c + gᵀ(u − u0) + ½ (u − u0)ᵀ H (u − u0)   [+ Σ_{i≤j≤k} t_ijk d_i d_j d_k]
//
// (the bracket, d = u − u0, only with Terms::kCubic: the search's final
// answer on a curved valley, tuning/trust_region.cpp),
// fitted by weighted ridge least squares, each point weighted by
// w_i = exp(−½ (‖u_i − u0‖ / h)²), h = max(2 r, 0.2), so the fit is local to the trust
// region of radius r around u0 yet uses every evaluation. Noise averages out
// in the regression instead of being differentiated: this is what lets the
// optimiser work on Lyapunov exponents, whose finite differences are noise
// (Conn, Scheinberg & Vicente 2009, "Introduction to Derivative-Free
// Optimization", ch. 4 and 10, regression models in trust regions).
#pragma once

#include <vector>

namespace ankletune::tuning {

class QuadraticModel {
 public:
  // Number of coefficients of a full quadratic in n variables.
  static int CoefficientCount(int n) { return 1 + n + n * (n + 1) / 2; }
  // ... and of one whose Hessian is diagonal.
  static int DiagonalCoefficientCount(int n) { return 1 + 2 * n; }
  // Monomials d_i d_j d_k (i ≤ j ≤ k) a cubic model adds to the full quadratic.
  static int CubicTermCount(int n) { return n * (n + 1) * (n + 2) / 6; }

  // kQuadratic: the full quadratic, its Hessian fitted diagonal while there
  // are fewer points than CoefficientCount; kDiagonal: the diagonal Hessian
  // always; kCubic: the full quadratic and the cubic monomials.
  enum class Terms { kQuadratic, kDiagonal, kCubic };

  // Returns false (model unusable) if there are fewer points than the
  // terms' coefficients (kCubic: the full quadratic's and the cubic's) or
  // the weighted system is singular. `ridge` is added to every coefficient,
  // `cubic_ridge` to the cubic ones as well, both in the scaled columns
  // (each of unit weighted norm): it shrinks cubic terms the data barely
  // determine towards the quadratic.
  bool Fit(const std::vector<std::vector<double>>& points, const std::vector<double>& values,
           const std::vector<double>& center, double radius, double ridge = 1e-8,
           Terms terms = Terms::kQuadratic, double cubic_ridge = 0.0);

  double Value(const std::vector<double>& u) const;
  std::vector<double> Gradient(const std::vector<double>& u) const;
  // Weighted RMS of the fit residuals: an estimate of the evaluation noise.
  double residual_rms() const { return residual_rms_; }
  const std::vector<double>& center() const { return center_; }
  // Schwarz's criterion of the fit, n_eff ln(weighted residual variance) +
  // coefficients × ln(n_eff), n_eff = (Σw)² / Σw² (lower: better), to choose
  // among the terms fitted to the same points and kernel.
  double information_criterion() const { return information_criterion_; }
  bool cubic() const { return cubic_; }
  // The terms of the last fit as asked ("quadratic", "diagonal", "cubic").
  Terms terms() const { return terms_; }
  const char* terms_name() const;
  // Standard error of Value(a) − Value(b) from the coefficients' covariance
  // under independent noise of the residual variance.
  double DifferenceStandardError(const std::vector<double>& a, const std::vector<double>& b) const;

 private:
  int n_ = 0;
  std::vector<double> center_;
  double c_ = 0.0;
  std::vector<double> g_;
  std::vector<double> h_;  // n×n row-major, symmetric
  double residual_rms_ = 0.0;
  double information_criterion_ = 0.0;
  bool cubic_ = false;
  Terms terms_ = Terms::kQuadratic;
  bool diagonal_ = false;
  std::vector<double> covariance_;  // of the scaled coefficients, p×p row-major
  std::vector<double> scale_;       // the columns' scale
  struct Cubic {
    int i, j, k;
    double coef;
  };
  std::vector<Cubic> t_;
};

}  // namespace ankletune::tuning
