#include "tuning/smooth_nlp.h"

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <stdexcept>

namespace ankletune::tuning {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class SmoothTnlp : public Ipopt::TNLP {
 public:
  SmoothTnlp(const SmoothFunction& f, const std::vector<SmoothFunction>& g,
             const std::vector<double>& lower, const std::vector<double>& upper,
             const std::vector<double>& start, double objective_scaling)
      : f_(f), g_(g), lower_(lower), upper_(upper), start_(start),
        objective_scaling_(objective_scaling) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = static_cast<Index>(lower_.size());
    m = static_cast<Index>(g_.size());
    nnz_jac_g = n * m;  // dense: a few variables
    nnz_h_lag = 0;      // limited-memory Hessian
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                       Number* g_u) override {
    for (Index i = 0; i < n; ++i) {
      x_l[i] = lower_[i];
      x_u[i] = upper_[i];
    }
    for (Index j = 0; j < m; ++j) {
      g_l[j] = -2e19;  // Ipopt's "minus infinity"
      g_u[j] = 0.0;
    }
    return true;
  }

  bool get_scaling_parameters(Number& obj_scaling, bool& use_x_scaling, Index,
                              Number*, bool& use_g_scaling, Index, Number*) override {
    obj_scaling = objective_scaling_;
    use_x_scaling = false;
    use_g_scaling = false;
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number*, Number*,
                          Index, bool init_lambda, Number*) override {
    if (!init_x || init_z || init_lambda) return false;
    for (Index i = 0; i < n; ++i) x[i] = start_[i];
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& obj_value) override {
    return Guard([&] {
      obj_value = f_.value(ToVector(n, x));
      return std::isfinite(obj_value);
    });
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* grad_f) override {
    return Guard([&] {
      const std::vector<double> g = f_.gradient(ToVector(n, x));
      if (g.size() != static_cast<size_t>(n)) return false;
      std::copy(g.begin(), g.end(), grad_f);
      return std::all_of(g.begin(), g.end(), [](double v) { return std::isfinite(v); });
    });
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
    return Guard([&] {
      const std::vector<double> u = ToVector(n, x);
      for (Index j = 0; j < m; ++j) {
        g[j] = g_[j].value(u);
        if (!std::isfinite(g[j])) return false;
      }
      return true;
    });
  }

  bool eval_jac_g(Index n, const Number* x, bool, Index m, Index, Index* iRow, Index* jCol,
                  Number* values) override {
    if (values == nullptr) {
      Index k = 0;
      for (Index j = 0; j < m; ++j) {
        for (Index i = 0; i < n; ++i, ++k) {
          iRow[k] = j;
          jCol[k] = i;
        }
      }
      return true;
    }
    return Guard([&] {
      const std::vector<double> u = ToVector(n, x);
      Index k = 0;
      for (Index j = 0; j < m; ++j) {
        const std::vector<double> grad = g_[j].gradient(u);
        if (grad.size() != static_cast<size_t>(n)) return false;
        for (Index i = 0; i < n; ++i, ++k) values[k] = grad[i];
      }
      return true;
    });
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index iter, Number obj_value, Number inf_pr,
                             Number, Number, Number, Number, Number, Number, Index,
                             const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    iterations_ = iter;
    (void)obj_value;
    (void)inf_pr;
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj_value,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    final_x_.assign(x, x + n);
    final_obj_ = obj_value;
  }

  const std::vector<double>& final_x() const { return final_x_; }
  double final_obj() const { return final_obj_; }
  int iterations() const { return iterations_; }

 private:
  static std::vector<double> ToVector(Index n, const Number* x) {
    return std::vector<double>(x, x + n);
  }
  // No exception may cross into Ipopt: a throwing model is an evaluation error.
  template <typename F>
  static bool Guard(F&& body) {
    try {
      return body();
    } catch (...) {
      return false;
    }
  }

  const SmoothFunction& f_;
  const std::vector<SmoothFunction>& g_;
  std::vector<double> lower_, upper_, start_;
  double objective_scaling_;
  std::vector<double> final_x_;
  double final_obj_ = std::numeric_limits<double>::quiet_NaN();
  int iterations_ = 0;
};

bool Feasible(const std::vector<double>& u, const std::vector<double>& lower,
              const std::vector<double>& upper, const std::vector<SmoothFunction>& g) {
  constexpr double kFeasibilityTolerance = 1e-8;
  for (size_t i = 0; i < u.size(); ++i) {
    if (!(u[i] >= lower[i] - kFeasibilityTolerance && u[i] <= upper[i] + kFeasibilityTolerance)) {
      return false;
    }
  }
  for (const auto& c : g) {
    const double v = c.value(u);
    if (!(v <= kFeasibilityTolerance)) return false;
  }
  return true;
}

}  // namespace

bool SmoothNlpOptions::IsValid(std::string* error) const {
  if (max_iterations < 1) {
    *error = "max_iterations must be >= 1, got " + std::to_string(max_iterations);
    return false;
  }
  if (!(tolerance > 0.0)) {
    *error = "tolerance must be > 0, got " + std::to_string(tolerance);
    return false;
  }
  if (!(objective_scaling > 0.0)) {
    *error = "objective_scaling must be > 0";
    return false;
  }
  return true;
}

std::string IpoptStatusName(int status) {
  switch (status) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
    default: return "Unknown_Status_" + std::to_string(status);
  }
}

SmoothNlpResult MinimizeSmooth(const SmoothFunction& objective,
                               const std::vector<SmoothFunction>& constraints,
                               const std::vector<double>& lower,
                               const std::vector<double>& upper,
                               const std::vector<double>& start,
                               const SmoothNlpOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("SmoothNlpOptions: " + error);
  if (lower.size() != upper.size() || lower.size() != start.size() || lower.empty()) {
    throw std::invalid_argument("MinimizeSmooth: lower, upper and start must have the same non-zero size");
  }
  std::vector<double> x0 = start;
  for (size_t i = 0; i < lower.size(); ++i) {
    if (!(lower[i] <= upper[i])) {
      throw std::invalid_argument("MinimizeSmooth: empty bounds for variable " + std::to_string(i));
    }
    x0[i] = std::clamp(x0[i], lower[i], upper[i]);
  }

  // Ipopt's sequential MUMPS keeps Fortran state between calls: concurrent
  // searches (one per terrain, shared_pool.h) take turns here; a solve is
  // milliseconds.
  static std::mutex solver_mutex;
  std::lock_guard<std::mutex> solver_lock(solver_mutex);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-9);
  app->Options()->SetStringValue("nlp_scaling_method", "gradient-based");

  SmoothNlpResult result;
  result.u = x0;
  result.objective = objective.value(x0);
  result.feasible = Feasible(x0, lower, upper, constraints);

  if (app->Initialize() != Ipopt::Solve_Succeeded) {
    result.ipopt_status = Ipopt::Invalid_Option;
    result.status_text = IpoptStatusName(result.ipopt_status);
    return result;
  }
  auto* raw = new SmoothTnlp(objective, constraints, lower, upper, x0, options.objective_scaling);
  Ipopt::SmartPtr<Ipopt::TNLP> tnlp = raw;
  const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(tnlp);
  result.ipopt_status = static_cast<int>(status);
  result.status_text = IpoptStatusName(result.ipopt_status);
  result.converged =
      status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  result.iterations = raw->iterations();

  // Keep Ipopt's point only if it is feasible and no worse than the start;
  // otherwise the start (already feasible or not) is the honest answer.
  if (!raw->final_x().empty()) {
    std::vector<double> x = raw->final_x();
    for (size_t i = 0; i < x.size(); ++i) x[i] = std::clamp(x[i], lower[i], upper[i]);
    const bool feasible = Feasible(x, lower, upper, constraints);
    const double f = objective.value(x);
    if (std::isfinite(f) && feasible && (!result.feasible || f <= result.objective)) {
      result.u = x;
      result.objective = f;
      result.feasible = true;
    }
  }
  return result;
}

}  // namespace ankletune::tuning
