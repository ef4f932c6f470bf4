#include "tuning/synthetic_problems.h"

#include <algorithm>
#include <cmath>

#include "tuning/synthetic_cost.h"

namespace ankletune::tuning {
namespace {

using Vec = std::vector<double>;

double Sq(double v) { return v * v; }

ParameterSpace WalkerSpace(size_t n) {
  ParameterSpace s;
  s.names = {"K_d_nm_per_deg", "K", "B_d_nms_per_deg"};
  s.lower = {5.0, 0.2, 0.0};
  s.upper = {25.0, 0.8, 0.1};
  s.start = {15.0, 0.45, 0.0};
  s.names.resize(std::min<size_t>(n, 3));
  s.lower.resize(s.names.size());
  s.upper.resize(s.names.size());
  s.start.resize(s.names.size());
  for (size_t i = s.names.size(); i < n; ++i) {
    s.names.push_back("v" + std::to_string(i));
    s.lower.push_back(0.0);
    s.upper.push_back(1.0);
    s.start.push_back(0.5);
  }
  return s;
}

bool NeverFalls(const Vec&) { return false; }

}  // namespace

std::vector<SyntheticProblem> WalkerShapedProblems() {
  std::vector<SyntheticProblem> out;
  {
    SyntheticProblem p;
    p.name = "valley2";
    p.space = WalkerSpace(2);
    p.true_cost = [](const Vec& u) {
      return Sq(u[0] - 0.6) + 6.0 * Sq(u[1] - 0.45 - 2.0 * Sq(u[0] - 0.6));
    };
    p.infeasible = NeverFalls;
    p.optimum_u = {0.6, 0.45};
    out.push_back(p);
  }
  {
    SyntheticProblem p;
    p.name = "bowl3";
    p.space = WalkerSpace(3);
    p.true_cost = [](const Vec& u) {
      const double z0 = u[0] - 0.665, z1 = u[1] - 0.7, z2 = u[2] - 0.21;
      return 4.0 * z0 * z0 + 3.0 * z1 * z1 + 2.0 * z2 * z2 + z0 * z1;
    };
    p.infeasible = NeverFalls;
    p.optimum_u = {0.665, 0.7, 0.21};
    out.push_back(p);
  }
  {
    SyntheticProblem p;
    p.name = "bound3";
    p.space = WalkerSpace(3);
    p.true_cost = [](const Vec& u) {
      return 1.5 * Sq(u[0] - 1.3) + 3.0 * Sq(u[1] - 0.5) + 2.0 * Sq(u[2] - 0.2) +
             0.8 * (u[0] - 1.3) * (u[1] - 0.5);
    };
    p.infeasible = NeverFalls;
    // On u0 = 1: ∂g/∂u1 = 6 (u1 − .5) + .8 (1 − 1.3) = 0.
    p.optimum_u = {1.0, 0.5 + 0.8 * 0.3 / 6.0, 0.2};
    out.push_back(p);
  }
  {
    SyntheticProblem p;
    p.name = "cliff3";
    p.space = WalkerSpace(3);
    p.true_cost = [](const Vec& u) {
      return 3.0 * Sq(u[0] - 0.78) + 3.0 * Sq(u[1] - 0.5) + 2.0 * Sq(u[2] - 0.15) +
             4.0 * (u[1] - 0.5) * Sq(u[0] - 0.78);
    };
    p.infeasible = [](const Vec& u) { return u[0] + 0.6 * u[2] > 0.95; };
    p.optimum_u = {0.78, 0.5, 0.15};
    out.push_back(p);
  }
  {
    SyntheticProblem p;
    p.name = "valley5";
    p.space = WalkerSpace(5);
    p.true_cost = [](const Vec& u) {
      return Sq(u[0] - 0.6) + 5.0 * Sq(u[1] - 0.45 - 1.5 * Sq(u[0] - 0.6)) +
             2.0 * Sq(u[2] - 0.3) + 1.5 * Sq(u[3] - 0.5) + 1.5 * Sq(u[4] - 0.6) +
             0.5 * (u[3] - 0.5) * (u[4] - 0.6);
    };
    p.infeasible = NeverFalls;
    p.optimum_u = {0.6, 0.45, 0.3, 0.5, 0.6};
    out.push_back(p);
  }
  for (auto& p : out) p.optimum_cost = p.true_cost(p.optimum_u);
  return out;
}

CostFunction MakeProblemCost(const SyntheticProblem& problem, const SyntheticNoiseOptions& noise) {
  return [problem, noise](const Vec& x, const std::vector<uint64_t>& seeds) {
    const Vec u = problem.space.ToUnit(x);
    Evaluation e;
    e.metrics["true_cost"] = problem.true_cost(u);
    if (problem.infeasible(u)) {
      e.cost = noise.fall_penalty;
      e.infeasible = true;
      return e;
    }
    // Hash noise keys on x bit for bit; the field on the unit coordinates.
    e.cost = e.metrics["true_cost"] +
             noise.sd * SyntheticNoise(noise.correlation > 0 ? u : x, seeds, noise.correlation);
    return e;
  };
}

double Regret(const SyntheticProblem& problem, const Vec& x, double fall_penalty) {
  const Vec u = problem.space.ToUnit(x);
  if (problem.infeasible(u)) return fall_penalty;
  return problem.true_cost(u) - problem.optimum_cost;
}

double RangeDistance(const SyntheticProblem& problem, const Vec& x) {
  const Vec u = problem.space.ToUnit(x);
  double d = 0.0;
  for (size_t i = 0; i < u.size(); ++i) d = std::max(d, std::abs(u[i] - problem.optimum_u[i]));
  return d;
}

}  // namespace ankletune::tuning
