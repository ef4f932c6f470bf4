// Noisy test problems shaped like the walker's tuning cost, with known
// optima, for comparing optimisers at equal rollout budgets
// (bench/tuning_optimiser_comparison_bench.cpp) and for the search's
// regression test.
//
// Each problem lives on the walker's variables (K_d [N·m/deg], K, B_d
// [N·m·s/deg], and for more variables further ones on [0, 1]), starts where
// the walker job starts (K_d 15, K 0.45, B_d 0) and is written in the unit
// box u ∈ [0, 1]^n:
//
//   cost(x, seeds) = g(u) + σ ε(u, seeds)     (ε: SyntheticNoise, hash or smooth)
//   cost(x, seeds) = fall_penalty, infeasible  where the walker would fall
//
//   valley2  g = (u0 − .6)² + 6 (u1 − .45 − 2 (u0 − .6)²)²              curved valley, interior
//   bowl3    g = 4 z0² + 3 z1² + 2 z2² + z0 z1,  z = u − (.665, .7, .21)  interior (the project's bowl)
//   bound3   g = 1.5 (u0 − 1.3)² + 3 (u1 − .5)² + 2 (u2 − .2)² + .8 (u0 − 1.3)(u1 − .5)
//            optimum on the bound u0 = 1 (the walker's cost still falls at the upper K_d)
//   cliff3   g = 3 (u0 − .78)² + 3 (u1 − .5)² + 2 (u2 − .15)² + 4 (u1 − .5)(u0 − .78)²,
//            falls where u0 + .6 u2 > .95 (a fall cliff 0.08 past the optimum in u0)
//   valley5  g = (u0 − .6)² + 5 (u1 − .45 − 1.5 (u0 − .6)²)² + 2 (u2 − .3)²
//              + 1.5 (u3 − .5)² + 1.5 (u4 − .6)² + .5 (u3 − .5)(u4 − .6)      curved valley, 5 variables
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "tuning/evaluation.h"
#include "tuning/trust_region.h"

namespace ankletune::tuning {

struct SyntheticProblem {
  std::string name;
  ParameterSpace space;
  std::function<double(const std::vector<double>& u)> true_cost;   // g(u), noise-free
  std::function<bool(const std::vector<double>& u)> infeasible;    // the walker would fall
  std::vector<double> optimum_u;   // argmin of g over the feasible box
  double optimum_cost = 0.0;       // g(optimum_u)
};

struct SyntheticNoiseOptions {
  double sd = 0.05;             // σ per rollout, cost units
  double correlation = 0.0;     // 0: hash noise; > 0: smooth field, fraction of the range
  double fall_penalty = 100.0;  // cost of an infeasible evaluation, as the walker job's
};

// The problems above, in that order.
std::vector<SyntheticProblem> WalkerShapedProblems();

// The noisy cost of `problem` (metrics: "true_cost").
CostFunction MakeProblemCost(const SyntheticProblem& problem, const SyntheticNoiseOptions& noise);

// Score of a returned point x (physical): true cost above the optimum, or the
// fall penalty when x is infeasible.
double Regret(const SyntheticProblem& problem, const std::vector<double>& x,
              double fall_penalty = SyntheticNoiseOptions{}.fall_penalty);
// Largest |u − u*| over the variables (fraction of each range).
double RangeDistance(const SyntheticProblem& problem, const std::vector<double>& x);

}  // namespace ankletune::tuning
