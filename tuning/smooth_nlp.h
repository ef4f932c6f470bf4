// Minimising a smooth model with Ipopt (coinor-libipopt 3.11, TNLP interface).
//
//   minimise    f(u)                 u ∈ R^n
//   subject to  lower ≤ u ≤ upper
//               g_j(u) ≤ 0,  j = 1..m   (smooth constraint models)
//
// f and g_j are cheap, smooth models (the tuning surrogates), never raw noisy
// measurements: Ipopt's line search and its limited-memory Hessian assume
// smoothness. Gradients are analytic (provided by the model). Every Ipopt
// return status is mapped: a run that does not converge still returns the
// best feasible point Ipopt visited, with `converged == false` and the status
// text saying why.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace ankletune::tuning {

// A smooth scalar function of u with its gradient.
struct SmoothFunction {
  std::function<double(const std::vector<double>& u)> value;
  std::function<std::vector<double>(const std::vector<double>& u)> gradient;
};

struct SmoothNlpOptions {
  int max_iterations = 200;
  double tolerance = 1e-8;
  double objective_scaling = 1.0;
  int print_level = 0;  // Ipopt's print_level; 0 keeps it silent
  bool IsValid(std::string* error) const;
};

struct SmoothNlpResult {
  std::vector<double> u;      // best feasible point found
  double objective = 0.0;
  int ipopt_status = 0;       // Ipopt ApplicationReturnStatus value
  std::string status_text;    // e.g. "Solve_Succeeded"
  bool converged = false;     // Solve_Succeeded or Solved_To_Acceptable_Level
  bool feasible = false;      // u satisfies bounds and constraints (1e-8)
  int iterations = 0;
};

// Throws std::invalid_argument if the sizes disagree or lower > upper.
SmoothNlpResult MinimizeSmooth(const SmoothFunction& objective,
                               const std::vector<SmoothFunction>& constraints,
                               const std::vector<double>& lower,
                               const std::vector<double>& upper,
                               const std::vector<double>& start,
                               const SmoothNlpOptions& options = {});

// The name of an Ipopt ApplicationReturnStatus value.
std::string IpoptStatusName(int status);

}  // namespace ankletune::tuning
