// A local quadratic response surface fitted to noisy evaluations.
//
//   m(u) = c + gᵀ(u − u0) + ½ (u − u0)ᵀ H (u − u0)
//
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

  // With fewer points than CoefficientCount the Hessian is fitted diagonal.
  // Returns false (model unusable) if there are fewer points than
  // DiagonalCoefficientCount or the weighted system is singular.
  bool Fit(const std::vector<std::vector<double>>& points, const std::vector<double>& values,
           const std::vector<double>& center, double radius, double ridge = 1e-8);

  double Value(const std::vector<double>& u) const;
  std::vector<double> Gradient(const std::vector<double>& u) const;
  // Weighted RMS of the fit residuals: an estimate of the evaluation noise.
  double residual_rms() const { return residual_rms_; }
  const std::vector<double>& center() const { return center_; }

 private:
  int n_ = 0;
  std::vector<double> center_;
  double c_ = 0.0;
  std::vector<double> g_;
  std::vector<double> h_;  // n×n row-major, symmetric
  double residual_rms_ = 0.0;
};

}  // namespace ankletune::tuning
