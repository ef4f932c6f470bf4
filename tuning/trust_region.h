// Derivative-free minimisation of a noisy, expensive cost over a box:
// a regression trust-region method whose sub-problems Ipopt solves.
//
//   minimise  E[cost(x, seeds)]   lower ≤ x ≤ upper,   E[metric_j(x)] ≤ / ≥ bound_j
//
// Variables are scaled to u ∈ [0, 1]^n. Each iteration fits a local
// quadratic model (QuadraticModel) to every evaluation so far, minimises it
// with Ipopt (MinimizeSmooth) over the trust box ‖u − u_c‖∞ ≤ r intersected
// with [0, 1]^n and the metric-constraint models, evaluates the candidate
// (plus `extra_points_per_iteration` geometry points around it, evaluated in
// parallel), and moves the centre only if the refitted model agrees that the
// candidate is better. The model averages noise that raw finite differences
// would amplify, so Ipopt never sees a noisy gradient. An evaluation marked
// infeasible (a fall) enters no model, a step onto one is refused, and the
// final minimiser is sought no farther than halfway from the centre to the
// nearest one. The final model is the quadratic, the diagonal-Hessian
// quadratic or (when the evaluations pay for its coefficients) the cubic,
// whichever Schwarz's criterion prefers; a richer model's minimiser is
// taken only inside the final trust region, with no fall within 0.1 of it,
// and within min_radius of the quadratic's, or farther when it predicts the
// quadratic's answer significantly worse (one-sided 5 %); else the
// quadratic's.
//
// All proposals are a deterministic function of the evaluations, so a job
// resumed from its EvaluationStore asks for the same points and ends at the
// same optimum as an uninterrupted run, whatever the thread count.
#pragma once

#include <chrono>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tuning/evaluation.h"

namespace ankletune::tuning {

struct ParameterSpace {
  std::vector<std::string> names;   // e.g. "K_d_nm_per_deg", "K", "B_d_nms_per_deg"
  std::vector<double> lower, upper;
  std::vector<double> start;        // current setting (regularisation target)
  bool IsValid(std::string* error) const;
  std::vector<double> ToUnit(const std::vector<double>& x) const;
  std::vector<double> FromUnit(const std::vector<double>& u) const;
};

// A bound on a metric the cost function reports, enforced through a
// quadratic model of that metric.
struct MetricConstraint {
  std::string metric;
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

struct TrustRegionOptions {
  int max_evaluations = 40;
  double initial_radius = 0.25;      // in unit-box coordinates
  // 0.05, not 0.01: at ±0.01 a step changes the cost by far less than the
  // noise and the centre stopped moving. BENCHMARKS.md (issue 23, 20 noise
  // streams, hash noise): median regret at 40 rollouts lower on bowl3,
  // bound3, cliff3, valley5 (e.g. bowl3 0.0030 → 0.0016), at 80 on bowl3,
  // bound3, valley5, higher on cliff3 at 80; no paired change significant.
  double min_radius = 0.05;
  double max_radius = 0.5;
  int extra_points_per_iteration = 1;
  int threads = 1;
  double wall_time_budget_s = std::numeric_limits<double>::infinity();
  uint64_t design_seed = 7;          // geometry points (not the cost's seeds)
  // Evaluates each batch instead of EvaluateBatch(cost, threads) when set.
  BatchEvaluator batch;
  bool IsValid(std::string* error) const;
};

struct TrustRegionIteration {
  int iteration = 0;
  std::vector<double> center_x;   // physical
  double radius = 0.0;
  double model_value = 0.0;       // model at the centre
  double model_noise = 0.0;       // residual RMS of the model fit
  bool accepted = false;
  std::string ipopt_status;
};

struct TrustRegionResult {
  std::vector<double> x;            // optimum (physical)
  double predicted_cost = 0.0;      // model value at x
  double model_noise = 0.0;
  std::string stop_reason;          // why the search ended
  bool converged = false;           // trust radius shrank below min_radius
  std::string ipopt_status;         // status of the last sub-problem
  bool ipopt_converged = false;
  std::vector<Evaluation> evaluations;     // in the order asked
  std::vector<TrustRegionIteration> iterations;
  int reused_evaluations = 0;       // found in the store (resume)
  // The model whose minimiser x is: "quadratic", "diagonal" or "cubic", and
  // why a richer model's answer was refused, if it was.
  std::string final_model = "quadratic";
  std::string final_model_note;
};

struct TrustRegionProgress {
  int evaluations_done = 0;
  int evaluations_total = 0;
  double best_cost = 0.0;
  std::vector<double> current_x;
  double elapsed_s = 0.0;
};
using ProgressCallback = std::function<void(const TrustRegionProgress&)>;

// Throws std::invalid_argument for invalid space or options.
TrustRegionResult MinimizeNoisyCost(const ParameterSpace& space, const CostFunction& cost,
                                    const std::vector<uint64_t>& seeds,
                                    const std::vector<MetricConstraint>& constraints,
                                    const TrustRegionOptions& options, EvaluationStore* store,
                                    const ProgressCallback& progress = {});

}  // namespace ankletune::tuning
