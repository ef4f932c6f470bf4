// Robust smoothed monotone B-spline surface fit (see lut_surface_fit.h).
#include "ident/lut_surface_fit.h"

#include <ceres/ceres.h>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>
#include <random>
#include <stdexcept>

namespace ankletune::ident {
namespace {

constexpr double kMadToSigma = 1.4826;      // MAD of a Gaussian -> sigma
constexpr double kHuberTuning = 1.345;      // 95 % efficiency at the Gaussian
constexpr double kCauchyTuning = 2.385;     // 95 % efficiency at the Gaussian
constexpr double kInitialSmoothness = 1e-4; // first (least-squares) pass
constexpr double kTwistWeight = 2.0;        // thin-plate: S_xx^2 + 2 S_xy^2 + S_yy^2
constexpr double kMonotoneWeight = 1e4;     // relative to one sample's weight
constexpr double kRidge = 1e-10;            // keeps H positive definite
constexpr int kIrlsIterations = 3;
constexpr int kBand = 7;                    // |di|, |dj| <= 3 couple in A^T A

// Symmetric normal matrix with the fixed pattern of a bicubic stencil,
// stored as n x (7*7) neighbour slots, plus the right-hand side.
class BandedNormal {
 public:
  BandedNormal(int nx, int ny)
      : nx_(nx), ny_(ny), h_(static_cast<size_t>(nx) * ny * kBand * kBand, 0.0),
        g_(static_cast<size_t>(nx) * ny, 0.0) {}

  void AddSample(const SplineStencil& s, double w, double m) {
    double b[16];
    for (int a = 0; a < 4; ++a)
      for (int c = 0; c < 4; ++c) b[a * 4 + c] = s.wx[a] * s.wy[c];
    for (int a = 0; a < 4; ++a) {
      for (int c = 0; c < 4; ++c) {
        const int p = s.first_index + a * ny_ + c;
        const double wb = w * b[a * 4 + c];
        g_[p] += wb * m;
        double* row = &h_[static_cast<size_t>(p) * kBand * kBand];
        for (int a2 = 0; a2 < 4; ++a2) {
          double* slot = row + (a2 - a + 3) * kBand + (3 - c);
          for (int c2 = 0; c2 < 4; ++c2) slot[c2] += wb * b[a2 * 4 + c2];
        }
      }
    }
  }

  // Adds k * d d^T for a difference d with entries coef at (i+di, j+dj).
  void AddDifference(int i, int j, const int (*offsets)[2], const double* coef, int count,
                     double k) {
    for (int u = 0; u < count; ++u) {
      const int p = (i + offsets[u][0]) * ny_ + j + offsets[u][1];
      for (int v = 0; v < count; ++v) {
        const int di = offsets[v][0] - offsets[u][0], dj = offsets[v][1] - offsets[u][1];
        h_[static_cast<size_t>(p) * kBand * kBand + (di + 3) * kBand + (dj + 3)] +=
            k * coef[u] * coef[v];
      }
    }
  }

  void Axpy(double k, const BandedNormal& o) {
    for (size_t i = 0; i < h_.size(); ++i) h_[i] += k * o.h_[i];
    for (size_t i = 0; i < g_.size(); ++i) g_[i] += k * o.g_[i];
  }

  // H = this + lambda * penalty (+ ridge), as a sparse matrix (full pattern).
  Eigen::SparseMatrix<double> Assemble(const BandedNormal& penalty, double lambda) const {
    const int n = nx_ * ny_;
    std::vector<Eigen::Triplet<double>> t;
    t.reserve(static_cast<size_t>(n) * kBand * kBand);
    double trace = 0.0;
    for (int p = 0; p < n; ++p) trace += h_[static_cast<size_t>(p) * kBand * kBand + 24];
    const double ridge = kRidge * std::max(trace / n, 1.0);
    for (int p = 0; p < n; ++p) {
      const int pi = p / ny_, pj = p % ny_;
      for (int di = -3; di <= 3; ++di) {
        for (int dj = -3; dj <= 3; ++dj) {
          const int qi = pi + di, qj = pj + dj;
          if (qi < 0 || qi >= nx_ || qj < 0 || qj >= ny_) continue;
          const size_t slot = static_cast<size_t>(p) * kBand * kBand + (di + 3) * kBand + dj + 3;
          double v = h_[slot] + lambda * penalty.h_[slot];
          if (di == 0 && dj == 0) v += ridge;
          t.emplace_back(p, qi * ny_ + qj, v);
        }
      }
    }
    Eigen::SparseMatrix<double> h(n, n);
    h.setFromTriplets(t.begin(), t.end());
    return h;
  }

  Eigen::VectorXd Rhs() const { return Eigen::Map<const Eigen::VectorXd>(g_.data(), g_.size()); }

 private:
  int nx_, ny_;
  std::vector<double> h_;
  std::vector<double> g_;
};

// One row of the smoothness penalty: sum_u coef[u] c(i + di_u, j + dj_u).
struct PenaltyRow {
  int i, j;
  const int (*offsets)[2];
  const double* coef;
  int count;
  double weight;
};

constexpr int kSecondDiffX[3][2] = {{-1, 0}, {0, 0}, {1, 0}};
constexpr int kSecondDiffY[3][2] = {{0, -1}, {0, 0}, {0, 1}};
constexpr int kTwist[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
constexpr double kSecondDiffCoef[3] = {1.0, -2.0, 1.0};
constexpr double kTwistCoef[4] = {1.0, -1.0, -1.0, 1.0};
constexpr int kThirdDiffX[4][2] = {{-1, 0}, {0, 0}, {1, 0}, {2, 0}};
constexpr int kThirdDiffY[4][2] = {{0, -1}, {0, 0}, {0, 1}, {0, 2}};
constexpr double kThirdDiffCoef[4] = {-1.0, 3.0, -3.0, 1.0};

// Order 2: thin-plate-like S_xx^2 + 2 S_xy^2 + S_yy^2 on control points
// (null space: planes). Order 3 (Eilers & Marx 1996, P-splines with d = 3):
// third differences along each axis, whose null space holds every
// biquadratic, so a smooth surface is not flattened at the domain edges
// where data sit on one side only.
std::vector<PenaltyRow> PenaltyRows(int nx, int ny, int order) {
  std::vector<PenaltyRow> rows;
  if (order == 2) {
    for (int i = 1; i + 1 < nx; ++i)
      for (int j = 0; j < ny; ++j) rows.push_back({i, j, kSecondDiffX, kSecondDiffCoef, 3, 1.0});
    for (int i = 0; i < nx; ++i)
      for (int j = 1; j + 1 < ny; ++j) rows.push_back({i, j, kSecondDiffY, kSecondDiffCoef, 3, 1.0});
    for (int i = 0; i + 1 < nx; ++i)
      for (int j = 0; j + 1 < ny; ++j) rows.push_back({i, j, kTwist, kTwistCoef, 4, kTwistWeight});
  } else {
    for (int i = 1; i + 2 < nx; ++i)
      for (int j = 0; j < ny; ++j) rows.push_back({i, j, kThirdDiffX, kThirdDiffCoef, 4, 1.0});
    for (int i = 0; i < nx; ++i)
      for (int j = 1; j + 2 < ny; ++j) rows.push_back({i, j, kThirdDiffY, kThirdDiffCoef, 4, 1.0});
  }
  return rows;
}

BandedNormal SmoothnessPenalty(int nx, int ny, int order) {
  BandedNormal p(nx, ny);
  for (const PenaltyRow& r : PenaltyRows(nx, ny, order))
    p.AddDifference(r.i, r.j, r.offsets, r.coef, r.count, r.weight);
  return p;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  return v[mid];
}

double RobustScale(const std::vector<double>& r) {
  const double med = Median(r);
  std::vector<double> dev(r.size());
  for (size_t i = 0; i < r.size(); ++i) dev[i] = std::abs(r[i] - med);
  return kMadToSigma * Median(std::move(dev));
}

// IRLS weight rho'(r^2) of Ceres' losses (Huber a, Cauchy b).
double RobustWeight(RobustLoss loss, double r, double scale) {
  switch (loss) {
    case RobustLoss::kNone:
      return 1.0;
    case RobustLoss::kHuber: {
      const double a = kHuberTuning * scale;
      return std::abs(r) <= a ? 1.0 : a / std::abs(r);
    }
    case RobustLoss::kCauchy: {
      const double z = r / (kCauchyTuning * scale);
      return 1.0 / (1.0 + z * z);
    }
  }
  return 1.0;
}

// All samples of one knot cell: they share the cell's 16 control points
// (parameter blocks of size 1), so one residual block per cell keeps the
// Jacobian in a few dense column strips instead of 10^5 tiny blocks.
// Ceres applies a LossFunction to a whole residual block, so the per-sample
// robust loss is applied here: r~ = sign(r) sqrt(rho(r^2)), whose sum of
// squares is exactly sum rho(r^2) (Ceres' own loss object evaluates rho),
// with dr~/dc = rho'(r^2) r / r~ * dr/dc.
class CellResidual final : public ceres::CostFunction {
 public:
  CellResidual(std::vector<std::array<double, 16>> weights, std::vector<double> m,
               const ceres::LossFunction* loss)
      : w_(std::move(weights)), m_(std::move(m)), loss_(loss) {
    set_num_residuals(static_cast<int>(m_.size()));
    mutable_parameter_block_sizes()->assign(16, 1);
  }
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    double c[16];
    for (int k = 0; k < 16; ++k) c[k] = p[k][0];
    for (size_t i = 0; i < m_.size(); ++i) {
      const std::array<double, 16>& w = w_[i];
      double e = -m_[i];
      for (int k = 0; k < 16; ++k) e += w[k] * c[k];
      double factor = 1.0;
      if (loss_ != nullptr) {
        double rho[3];
        loss_->Evaluate(e * e, rho);
        const double rt = std::sqrt(std::max(rho[0], 0.0));
        factor = rt > 0.0 ? rho[1] * std::abs(e) / rt : std::sqrt(rho[1]);
        e = e >= 0.0 ? rt : -rt;
      }
      r[i] = e;
      if (jac != nullptr)
        for (int k = 0; k < 16; ++k)
          if (jac[k] != nullptr) jac[k][i] = factor * w[k];
    }
    return true;
  }

 private:
  std::vector<std::array<double, 16>> w_;
  std::vector<double> m_;
  const ceres::LossFunction* loss_;
};

// sqrt(k) * sum coef_u c_u: a smoothness difference.
class DifferenceResidual final : public ceres::CostFunction {
 public:
  DifferenceResidual(const double* coef, int count, double sqrt_k) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->assign(count, 1);
    for (int u = 0; u < count; ++u) coef_[u] = sqrt_k * coef[u];
    count_ = count;
  }
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    double sum = 0.0;
    for (int u = 0; u < count_; ++u) sum += coef_[u] * p[u][0];
    r[0] = sum;
    if (jac != nullptr)
      for (int u = 0; u < count_; ++u)
        if (jac[u] != nullptr) jac[u][0] = coef_[u];
    return true;
  }

 private:
  std::array<double, 4> coef_{};
  int count_ = 0;
};

// sqrt(k) * max(0, delta - (c_next - c)): one-sided monotonicity penalty.
class MonotoneResidual final : public ceres::SizedCostFunction<1, 1, 1> {
 public:
  MonotoneResidual(double delta, double sqrt_k) : delta_(delta), sqrt_k_(sqrt_k) {}
  bool Evaluate(double const* const* p, double* r, double** jac) const override {
    const double gap = delta_ - (p[1][0] - p[0][0]);
    const bool active = gap > 0.0;
    r[0] = active ? sqrt_k_ * gap : 0.0;
    if (jac != nullptr) {
      if (jac[0] != nullptr) jac[0][0] = active ? sqrt_k_ : 0.0;
      if (jac[1] != nullptr) jac[1][0] = active ? -sqrt_k_ : 0.0;
    }
    return true;
  }

 private:
  double delta_, sqrt_k_;
};

class Solver {
 public:
  bool Solve(const Eigen::SparseMatrix<double>& h, const Eigen::VectorXd& g, Eigen::VectorXd* c) {
    if (!analysed_) {
      ldlt_.analyzePattern(h);
      analysed_ = true;
    }
    ldlt_.factorize(h);
    if (ldlt_.info() != Eigen::Success) return false;
    *c = ldlt_.solve(g);
    return ldlt_.info() == Eigen::Success;
  }
  const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>& ldlt() const { return ldlt_; }

 private:
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt_;
  bool analysed_ = false;
};


}  // namespace

const char* RobustLossName(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kNone:
      return "none";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
  }
  return "?";
}

bool SurfaceFitOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (nx < 4 || ny < 4) return fail("grid must be >= 4x4 control points");
  if (!(x_max > x_min) || !(y_max > y_min)) return fail("domain has zero width");
  if (fixed_smoothness_weight < 0.0 && smoothness_weights.empty())
    return fail("no smoothness weights to cross-validate");
  for (double w : smoothness_weights)
    if (!(w >= 0.0)) return fail("smoothness weights must be >= 0");
  if (cv_folds < 2) return fail("cv_folds must be >= 2");
  if (cv_block_samples < 1) return fail("cv_block_samples must be >= 1");
  if (penalty_order != 2 && penalty_order != 3) return fail("penalty_order must be 2 or 3");
  if (max_iterations < 1) return fail("max_iterations must be >= 1");
  if (num_threads < 1) return fail("num_threads must be >= 1");
  return true;
}

SurfaceFitResult FitSurface(const std::vector<double>& x, const std::vector<double>& y,
                            const std::vector<double>& m, const SurfaceFitOptions& options,
                            const std::vector<std::array<double, 2>>& se_points) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("FitSurface: " + error);
  if (x.size() != y.size() || x.size() != m.size())
    throw std::invalid_argument("FitSurface: x, y, m differ in length");
  const size_t n = x.size();
  const int nx = options.nx, ny = options.ny, ncp = nx * ny;
  if (n < static_cast<size_t>(ncp))
    throw std::invalid_argument("FitSurface: fewer samples than control points");

  const auto t_start = std::chrono::steady_clock::now();
  auto report = [&](const std::string& line) {
    if (!options.progress) return;
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
    char prefix[32];
    std::snprintf(prefix, sizeof prefix, "[%7.3f s] ", t);
    options.progress(prefix + line);
  };
  SurfaceFitResult result;
  result.surface = BsplineSurface(nx, ny, options.x_min, options.x_max, options.y_min,
                                  options.y_max);
  const BsplineSurface& layout = result.surface;
  std::vector<SplineStencil> stencils(n);
  for (size_t i = 0; i < n; ++i) stencils[i] = layout.Stencil(x[i], y[i]);

  const BandedNormal penalty = SmoothnessPenalty(nx, ny, options.penalty_order);
  const double per_cp = static_cast<double>(n) / ncp;
  Solver solver;
  Eigen::VectorXd c(ncp);
  std::vector<double> r(n), w(n, 1.0);
  auto residuals = [&](const Eigen::VectorXd& cp) {
    for (size_t i = 0; i < n; ++i) r[i] = BsplineSurface::Apply(stencils[i], ny, cp.data()) - m[i];
  };
  auto weighted_solve = [&](double lambda) {
    BandedNormal a(nx, ny);
    for (size_t i = 0; i < n; ++i) a.AddSample(stencils[i], w[i], m[i]);
    if (!solver.Solve(a.Assemble(penalty, lambda * per_cp), a.Rhs(), &c))
      throw std::runtime_error("FitSurface: normal equations are singular");
    residuals(c);
  };

  // Pass 1: least squares for the residual scale.
  const double lambda0 = options.fixed_smoothness_weight >= 0.0 ? options.fixed_smoothness_weight
                                                                 : kInitialSmoothness;
  weighted_solve(lambda0);
  double scale = RobustScale(r);
  double m_abs_max = 0.0;
  for (double v : m) m_abs_max = std::max(m_abs_max, std::abs(v));
  const double scale_floor = 1e-9 * std::max(1.0, m_abs_max);
  scale = std::max(scale, scale_floor);
  if (options.loss != RobustLoss::kNone) {
    for (int it = 0; it < kIrlsIterations; ++it) {
      for (size_t i = 0; i < n; ++i) w[i] = RobustWeight(options.loss, r[i], scale);
      weighted_solve(lambda0);
      scale = std::max(RobustScale(r), scale_floor);
    }
    for (size_t i = 0; i < n; ++i) w[i] = RobustWeight(options.loss, r[i], scale);
  }
  report("first pass: robust scale " + std::to_string(scale) + " N·m");

  // Cross-validation of the smoothness weight at fixed weights.
  double lambda = lambda0;
  if (options.fixed_smoothness_weight < 0.0) {
    const int k = options.cv_folds;
    const size_t block = static_cast<size_t>(options.cv_block_samples);
    const size_t n_blocks = (n + block - 1) / block;
    std::vector<int> block_fold(n_blocks);
    for (size_t b = 0; b < n_blocks; ++b) block_fold[b] = static_cast<int>(b % k);
    std::mt19937_64 rng(options.seed);
    std::shuffle(block_fold.begin(), block_fold.end(), rng);
    std::vector<BandedNormal> folds(k, BandedNormal(nx, ny));
    std::vector<size_t> fold_size(k, 0);
    for (size_t i = 0; i < n; ++i) {
      const int f = block_fold[i / block];
      folds[f].AddSample(stencils[i], w[i], m[i]);
      ++fold_size[f];
    }
    BandedNormal total(nx, ny);
    for (const auto& f : folds) total.Axpy(1.0, f);
    std::vector<char> inlier(n);
    for (size_t i = 0; i < n; ++i) inlier[i] = std::abs(r[i]) <= kOutlierScale * scale;
    // The table is used uniformly over its domain, so held-out errors are
    // weighted by the inverse sample density of their knot cell: sparse
    // edges of the sweep count as much as its dense middle.
    std::vector<double> cell_count(static_cast<size_t>(ncp), 0.0);
    for (size_t i = 0; i < n; ++i) cell_count[stencils[i].first_index] += 1.0;
    double best = std::numeric_limits<double>::infinity();
    for (double cand : options.smoothness_weights) {
      double sse = 0.0, count = 0.0;
      for (int f = 0; f < k; ++f) {
        BandedNormal train = total;
        train.Axpy(-1.0, folds[f]);
        const double train_per_cp = static_cast<double>(n - fold_size[f]) / ncp;
        Eigen::VectorXd cf;
        if (!solver.Solve(train.Assemble(penalty, cand * train_per_cp), train.Rhs(), &cf)) {
          sse = std::numeric_limits<double>::infinity();
          break;
        }
        for (size_t i = 0; i < n; ++i) {
          if (block_fold[i / block] != f || !inlier[i]) continue;
          const double e = BsplineSurface::Apply(stencils[i], ny, cf.data()) - m[i];
          const double wd = 1.0 / cell_count[stencils[i].first_index];
          sse += wd * e * e;
          count += wd;
        }
      }
      const double cv = count > 0.0 ? std::sqrt(sse / count) : std::numeric_limits<double>::infinity();
      result.cv_curve.push_back({cand, cv});
      char line[128];
      std::snprintf(line, sizeof line, "cv: smoothness %.3g -> held-out rms %.4f N·m", cand, cv);
      report(line);
      if (cv < best) {
        best = cv;
        lambda = cand;
      }
    }
    result.cv_rms_nm = best;
    weighted_solve(lambda);
    if (options.loss != RobustLoss::kNone) {
      for (size_t i = 0; i < n; ++i) w[i] = RobustWeight(options.loss, r[i], scale);
      weighted_solve(lambda);
      scale = std::max(RobustScale(r), scale_floor);
    }
  }
  result.smoothness_weight = lambda;

  // Final fit in Ceres with the exact robust loss and the monotone penalty.
  std::vector<double>& cp = result.surface.control_points();
  for (int p = 0; p < ncp; ++p) cp[p] = c[p];
  result.unconstrained = result.surface;
  ceres::Problem::Options problem_options;
  problem_options.disable_all_safety_checks = true;
  ceres::Problem problem(problem_options);
  std::unique_ptr<ceres::LossFunction> loss;
  if (options.loss == RobustLoss::kHuber) loss = std::make_unique<ceres::HuberLoss>(kHuberTuning * scale);
  if (options.loss == RobustLoss::kCauchy)
    loss = std::make_unique<ceres::CauchyLoss>(kCauchyTuning * scale);
  for (int p = 0; p < ncp; ++p) problem.AddParameterBlock(&cp[p], 1);
  {
    // Group samples by knot cell (first_index identifies the cell).
    std::vector<int> order(n);
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return stencils[a].first_index < stencils[b].first_index;
    });
    std::vector<double*> blocks(16);
    for (size_t start = 0; start < n;) {
      const int cell = stencils[order[start]].first_index;
      size_t end = start;
      while (end < n && stencils[order[end]].first_index == cell) ++end;
      std::vector<std::array<double, 16>> weights(end - start);
      std::vector<double> values(end - start);
      for (size_t k = start; k < end; ++k) {
        const SplineStencil& s = stencils[order[k]];
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b) weights[k - start][a * 4 + b] = s.wx[a] * s.wy[b];
        values[k - start] = m[order[k]];
      }
      for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) blocks[a * 4 + b] = &cp[cell + a * ny + b];
      problem.AddResidualBlock(new CellResidual(std::move(weights), std::move(values), loss.get()),
                               nullptr, blocks);
      start = end;
    }
  }
  const double sqrt_lambda = std::sqrt(lambda * per_cp);
  auto add_difference = [&](int i, int j, const int (*off)[2], const double* coef, int count,
                            double k) {
    std::vector<double*> b(count);
    for (int u = 0; u < count; ++u) b[u] = &cp[(i + off[u][0]) * ny + j + off[u][1]];
    problem.AddResidualBlock(new DifferenceResidual(coef, count, k), nullptr, b);
  };
  if (lambda > 0.0) {
    for (const PenaltyRow& row : PenaltyRows(nx, ny, options.penalty_order))
      add_difference(row.i, row.j, row.offsets, row.coef, row.count, sqrt_lambda * std::sqrt(row.weight));
  }
  if (options.enforce_monotone_x) {
    const double delta = options.min_slope_x * layout.knot_step_x();
    const double sqrt_k = std::sqrt(kMonotoneWeight * per_cp);
    for (int i = 0; i + 1 < nx; ++i)
      for (int j = 0; j < ny; ++j)
        problem.AddResidualBlock(new MonotoneResidual(delta, sqrt_k), nullptr, &cp[i * ny + j],
                                 &cp[(i + 1) * ny + j]);
  }
  report("ceres problem built");
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver_options.num_threads = options.num_threads;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.minimizer_progress_to_stdout = options.verbose;
  solver_options.logging_type = options.verbose ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
  // The start is the IRLS solution of the same objective: one or two steps
  // settle the exact loss and the monotonicity penalty.
  solver_options.function_tolerance = 1e-8;
  solver_options.parameter_tolerance = 1e-8;
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);
  result.ceres_iterations = static_cast<int>(summary.iterations.size());
  result.ceres_usable = summary.IsSolutionUsable();
  result.ceres_time_s = summary.total_time_in_seconds;
  result.ceres_report = options.verbose ? summary.FullReport() : summary.BriefReport();
  report("ceres: " + summary.BriefReport());

  // Final residuals, scale, outliers.
  for (int p = 0; p < ncp; ++p) c[p] = cp[p];
  residuals(c);
  scale = std::max(RobustScale(r), scale_floor);
  result.robust_scale_nm = scale;
  double sse = 0.0, sae = 0.0;
  size_t inliers = 0;
  for (size_t i = 0; i < n; ++i) {
    if (std::abs(r[i]) > kOutlierScale * scale) {
      ++result.n_outliers;
      continue;
    }
    sse += r[i] * r[i];
    sae += std::abs(r[i]);
    ++inliers;
  }
  result.rms_inlier_nm = inliers > 0 ? std::sqrt(sse / inliers) : 0.0;
  result.mae_inlier_nm = inliers > 0 ? sae / inliers : 0.0;
  result.residuals_nm = r;

  report("residuals done");
  // Standard errors from the penalised normal matrix at the solution.
  if (!se_points.empty()) {
    BandedNormal a(nx, ny);
    for (size_t i = 0; i < n; ++i) a.AddSample(stencils[i], RobustWeight(options.loss, r[i], scale), 0.0);
    Solver se_solver;
    Eigen::VectorXd dummy;
    if (!se_solver.Solve(a.Assemble(penalty, lambda * per_cp), Eigen::VectorXd::Zero(ncp), &dummy))
      throw std::runtime_error("FitSurface: covariance matrix is singular");
    result.std_err_nm.resize(se_points.size());
    Eigen::VectorXd e = Eigen::VectorXd::Zero(ncp);
    for (size_t k = 0; k < se_points.size(); ++k) {
      const SplineStencil s = layout.Stencil(se_points[k][0], se_points[k][1]);
      for (int aa = 0; aa < 4; ++aa)
        for (int bb = 0; bb < 4; ++bb) e[s.first_index + aa * ny + bb] = s.wx[aa] * s.wy[bb];
      const Eigen::VectorXd z = se_solver.ldlt().solve(e);
      result.std_err_nm[k] = scale * std::sqrt(std::max(0.0, e.dot(z)));
      for (int aa = 0; aa < 4; ++aa)
        for (int bb = 0; bb < 4; ++bb) e[s.first_index + aa * ny + bb] = 0.0;
    }
  }
  return result;
}

}  // namespace ankletune::ident
