#include "tuning/trust_region.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include "tuning/quadratic_model.h"
#include "tuning/smooth_nlp.h"

namespace ankletune::tuning {
namespace {

using Vec = std::vector<double>;

// The trust box [lo, lo + 2r] per axis, shifted to lie inside [0, 1].
void TrustBox(const Vec& center, double radius, Vec* lo, Vec* hi) {
  const size_t n = center.size();
  lo->resize(n);
  hi->resize(n);
  const double width = std::min(1.0, 2.0 * radius);
  for (size_t i = 0; i < n; ++i) {
    (*lo)[i] = std::clamp(center[i] - radius, 0.0, 1.0 - width);
    (*hi)[i] = (*lo)[i] + width;
  }
}

// Centre and axial points of the trust box: 1 + 2n points, as many as a
// quadratic with a diagonal Hessian has coefficients (QuadraticModel fits the
// cross terms once the search has added enough points). Corner points
// would cost 2^n more evaluations before the first step: 15 of a budget of
// 20 with three variables.
std::vector<Vec> InitialDesign(const Vec& center, double radius) {
  Vec lo, hi;
  TrustBox(center, radius, &lo, &hi);
  const size_t n = center.size();
  Vec mid(n);
  for (size_t i = 0; i < n; ++i) mid[i] = std::clamp(center[i], lo[i], hi[i]);
  std::vector<Vec> design{mid};
  for (size_t i = 0; i < n; ++i) {
    Vec a = mid, b = mid;
    a[i] = lo[i];
    b[i] = hi[i];
    // A centre on a bound would coincide with one axial point: the second
    // goes halfway, so that every axis still holds three levels.
    if (a[i] == mid[i]) a[i] = 0.5 * (mid[i] + hi[i]);
    if (b[i] == mid[i]) b[i] = 0.5 * (lo[i] + mid[i]);
    design.push_back(a);
    design.push_back(b);
  }
  // Remove duplicates that clamping can create.
  std::vector<Vec> unique;
  for (const Vec& p : design) {
    if (std::find(unique.begin(), unique.end(), p) == unique.end()) unique.push_back(p);
  }
  return unique;
}

std::vector<Vec> UnitPoints(const ParameterSpace& space, const std::vector<Evaluation>& evals,
                            std::vector<double>* values, const std::string& metric = "") {
  std::vector<Vec> pts;
  values->clear();
  for (const auto& e : evals) {
    // A failed evaluation has no value; an infeasible one (a fall) has a
    // penalty, a cliff no quadratic should be bent through.
    if (!e.ok || e.infeasible) continue;
    double v = e.cost;
    if (!metric.empty()) {
      const auto it = e.metrics.find(metric);
      if (it == e.metrics.end() || !std::isfinite(it->second)) continue;
      v = it->second;
    }
    pts.push_back(space.ToUnit(e.x));
    values->push_back(v);
  }
  return pts;
}

struct SubProblem {
  QuadraticModel objective;
  std::vector<QuadraticModel> metric_models;
  // A constraint whose metric no evaluation reports (or too few do) cannot
  // be modelled yet; it is inactive rather than blocking the objective.
  std::vector<bool> active;
  bool ok = false;
};

// The final answer's model may add the cubic terms when the evaluations
// can pay for them: at least this many points per coefficient (the fit is
// not an interpolation) and this many rollouts (each seed of an evaluation
// one) per coefficient (its noise averaged), with a ridge on the cubic
// coefficients that shrinks what the noise leaves undetermined. Without the
// ridge the cubic fits the noise (BENCHMARKS.md, issue 23): at 3 rollouts
// per coefficient the 40-rollout answers on valley2 got worse in 5 of the 7
// streams where it was taken, and with 20 evaluations for 20 coefficients
// (three variables, no points rule) bowl3's median regret under smooth noise
// rose 0.0017 → 0.0053 and one answer on cliff3 fell. With the ridge 0.1,
// 3 rollouts per coefficient: valley2 under smooth noise 0.0037 → 0.0025 at
// 40 rollouts and 0.0017 → 0.0009 at 80 against ridge 0 at 5 per coefficient.
constexpr double kCubicPointsPerCoefficient = 1.5;
constexpr double kCubicRolloutsPerCoefficient = 3.0;
constexpr double kCubicRidge = 0.1;

// `final_answer`: the objective's model is whichever of the quadratic, the
// quadratic with a diagonal Hessian and (when the evaluations pay for it)
// the cubic Schwarz's criterion prefers. The diagonal model spends no
// coefficients on cross terms the noise hides (5 variables: 10 of 21); a
// quadratic fitted over the geometry points' spread to a curved valley puts
// its minimiser off the valley floor by about the curvature times that
// spread squared (valley2: u1 0.47-0.48 against 0.45), a bias more
// evaluations do not remove, which the cubic term d1 d0² models. The
// iterations keep the quadratic: choosing there too made the paths worse
// (bound3 at 20 rollouts, BENCHMARKS.md).
SubProblem FitModels(const ParameterSpace& space, const std::vector<Evaluation>& evals,
                     const std::vector<MetricConstraint>& constraints, const Vec& center,
                     double radius, bool final_answer = false) {
  SubProblem sp;
  Vec values;
  std::vector<Vec> pts = UnitPoints(space, evals, &values);
  sp.ok = sp.objective.Fit(pts, values, center, radius);
  if (sp.ok && final_answer) {
    using Terms = QuadraticModel::Terms;
    QuadraticModel diagonal;
    if (diagonal.Fit(pts, values, center, radius, 1e-8, Terms::kDiagonal) &&
        diagonal.information_criterion() < sp.objective.information_criterion()) {
      sp.objective = diagonal;
    }
    const int n = static_cast<int>(center.size());
    const double coefficients =
        QuadraticModel::CoefficientCount(n) + QuadraticModel::CubicTermCount(n);
    size_t rollouts = 0;
    for (const auto& e : evals) {
      if (e.ok && !e.infeasible) rollouts += e.seeds.size();
    }
    QuadraticModel cubic;
    if (pts.size() >= kCubicPointsPerCoefficient * coefficients &&
        rollouts >= kCubicRolloutsPerCoefficient * coefficients &&
        cubic.Fit(pts, values, center, radius, 1e-8, Terms::kCubic, kCubicRidge) &&
        cubic.information_criterion() < sp.objective.information_criterion()) {
      sp.objective = cubic;
    }
  }
  for (const auto& c : constraints) {
    QuadraticModel m;
    pts = UnitPoints(space, evals, &values, c.metric);
    sp.active.push_back(m.Fit(pts, values, center, radius));
    sp.metric_models.push_back(m);
  }
  return sp;
}

// The models know nothing of a fall cliff: every infeasible evaluation q
// seen from the (feasible) centre c bounds the sub-problem by the plane
// halfway to it, (u − c)·(q − c) ≤ ½ ‖q − c‖², a linear estimate of where the
// cliff begins that holds across the whole box, not only near q.
std::vector<SmoothFunction> HalfwayPlanes(const std::vector<Vec>& infeasible, const Vec& center) {
  std::vector<SmoothFunction> g;
  for (const Vec& q : infeasible) {
    Vec d(q.size());
    double half = 0.0;
    for (size_t i = 0; i < q.size(); ++i) {
      d[i] = q[i] - center[i];
      half += 0.5 * d[i] * d[i];
    }
    if (!(half > 0)) continue;
    g.push_back({[d, center, half](const Vec& u) {
                   double v = -half;
                   for (size_t i = 0; i < u.size(); ++i) v += (u[i] - center[i]) * d[i];
                   return v;
                 },
                 [d](const Vec&) { return d; }});
  }
  return g;
}

// Minimises the models over the box [lo, hi] (which holds the centre).
SmoothNlpResult SolveSubProblem(const SubProblem& sp,
                                const std::vector<MetricConstraint>& constraints,
                                const Vec& center, const Vec& lo, const Vec& hi,
                                const std::vector<Vec>& infeasible) {
  SmoothFunction f{[&](const Vec& u) { return sp.objective.Value(u); },
                   [&](const Vec& u) { return sp.objective.Gradient(u); }};
  std::vector<SmoothFunction> g = HalfwayPlanes(infeasible, center);
  for (size_t j = 0; j < constraints.size(); ++j) {
    if (!sp.active[j]) continue;
    const QuadraticModel& m = sp.metric_models[j];
    if (std::isfinite(constraints[j].upper)) {
      const double ub = constraints[j].upper;
      g.push_back({[&m, ub](const Vec& u) { return m.Value(u) - ub; },
                   [&m](const Vec& u) { return m.Gradient(u); }});
    }
    if (std::isfinite(constraints[j].lower)) {
      const double lb = constraints[j].lower;
      g.push_back({[&m, lb](const Vec& u) { return lb - m.Value(u); },
                   [&m](const Vec& u) {
                     Vec grad = m.Gradient(u);
                     for (double& v : grad) v = -v;
                     return grad;
                   }});
    }
  }
  Vec start = center;
  for (size_t i = 0; i < start.size(); ++i) start[i] = std::clamp(start[i], lo[i], hi[i]);
  return MinimizeSmooth(f, g, lo, hi, start);
}

// Unit-box distance below which a new point would tell the model nothing an
// earlier one did not (with common random numbers its noise is nearly the
// same): Ipopt often returns points just inside a box corner already asked.
constexpr double kNearPointTolerance = 1e-3;
// Smallest offset of the geometry points from the candidate: half the
// model's narrowest kernel (QuadraticModel). Points closer than that to a
// resting centre differ by less than the noise and teach the model nothing;
// spread out, they keep averaging the noise as the budget grows.
constexpr double kMinGeometryOffset = 0.1;

double InfNorm(const Vec& a, const Vec& b) {
  double d = 0.0;
  for (size_t i = 0; i < a.size(); ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

// One-sided 5 % test of a richer final model's gain over the quadratic's
// answer (FinalAnswerRefused).
constexpr double kFinalModelGainZ = 1.645;

// The final answer of a model richer than the quadratic (the diagonal or
// the cubic that Schwarz's criterion preferred, FitModels' final_answer) is
// taken only inside the final trust region around the centre, and only as a
// refinement of the quadratic's answer, the model every step of the search
// was judged by: within min_radius of it, or farther when the richer model
// predicts the quadratic's answer worse than its own by more than
// kFinalModelGainZ standard errors of that difference. On the walker
// (63 kN/m, SimulatedTuning, tests/tuning/search_regression_test.cpp) the
// diagonal model's minimiser lay 0.29 of K's range from the quadratic's,
// where the cost is flat within the noise (gain 0.017 ± 0.087), and fell
// on a fresh seed. Nor is it taken with a fall within kMinGeometryOffset
// (the models see only the feasible points, and a richer one bends most
// where they end): at 25 kN/m the diagonal model's minimiser, 0.04 from
// the quadratic's and 0.09 from a tuning fall, fell on a fresh seed where
// the quadratic's did not. On the synthetic problems the diagonal model's answers
// lie within 0.008 of the quadratic's and the cubic's that remove valley2's
// bias within 0.05 or with gains of 2-6 standard errors (BENCHMARKS.md).
// Returns why the answer is refused ("" when it is not).
std::string FinalAnswerRefused(const Vec& center, double radius, double refine_radius,
                               const std::vector<Vec>& infeasible,
                               const SmoothNlpResult& quadratic_answer,
                               const QuadraticModel& chosen, const SmoothNlpResult& answer) {
  if (InfNorm(answer.u, center) > radius) return "outside the final trust region";
  for (const Vec& q : infeasible) {
    if (InfNorm(q, answer.u) <= kMinGeometryOffset) return "a fall within the geometry spread";
  }
  const double gain = chosen.Value(quadratic_answer.u) - answer.objective;
  const double gain_se = chosen.DifferenceStandardError(quadratic_answer.u, answer.u);
  if (InfNorm(answer.u, quadratic_answer.u) > refine_radius &&
      !(gain > kFinalModelGainZ * gain_se)) {
    return "farther than min_radius from the quadratic's answer and not significantly better";
  }
  return "";
}

}  // namespace

bool ParameterSpace::IsValid(std::string* error) const {
  const size_t n = names.size();
  if (n == 0) {
    *error = "no tuning variables";
    return false;
  }
  if (lower.size() != n || upper.size() != n || start.size() != n) {
    *error = "names, lower, upper and start must have the same length";
    return false;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!(std::isfinite(lower[i]) && std::isfinite(upper[i]) && lower[i] < upper[i])) {
      *error = "variable '" + names[i] + "': empty bounds [" + std::to_string(lower[i]) + ", " +
               std::to_string(upper[i]) + "]";
      return false;
    }
    if (!(start[i] >= lower[i] && start[i] <= upper[i])) {
      *error = "variable '" + names[i] + "': start " + std::to_string(start[i]) +
               " outside [" + std::to_string(lower[i]) + ", " + std::to_string(upper[i]) + "]";
      return false;
    }
  }
  return true;
}

Vec ParameterSpace::ToUnit(const Vec& x) const {
  Vec u(x.size());
  for (size_t i = 0; i < x.size(); ++i) u[i] = (x[i] - lower[i]) / (upper[i] - lower[i]);
  return u;
}

Vec ParameterSpace::FromUnit(const Vec& u) const {
  Vec x(u.size());
  for (size_t i = 0; i < u.size(); ++i) x[i] = lower[i] + u[i] * (upper[i] - lower[i]);
  return x;
}

bool TrustRegionOptions::IsValid(std::string* error) const {
  if (max_evaluations < 1) {
    *error = "max_evaluations must be >= 1";
    return false;
  }
  if (!(min_radius > 0 && min_radius <= initial_radius && initial_radius <= max_radius &&
        max_radius <= 0.5)) {
    *error = "radii must satisfy 0 < min_radius <= initial_radius <= max_radius <= 0.5";
    return false;
  }
  if (extra_points_per_iteration < 0 || threads < 1) {
    *error = "extra_points_per_iteration must be >= 0 and threads >= 1";
    return false;
  }
  if (!(wall_time_budget_s > 0)) {
    *error = "wall_time_budget_s must be > 0";
    return false;
  }
  return true;
}

TrustRegionResult MinimizeNoisyCost(const ParameterSpace& space, const CostFunction& cost,
                                    const std::vector<uint64_t>& seeds,
                                    const std::vector<MetricConstraint>& constraints,
                                    const TrustRegionOptions& options, EvaluationStore* store,
                                    const ProgressCallback& progress) {
  std::string error;
  if (!space.IsValid(&error)) throw std::invalid_argument("tuning space: " + error);
  if (!options.IsValid(&error)) throw std::invalid_argument("trust-region options: " + error);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };

  TrustRegionResult result;
  auto best_cost = [&] {
    double b = std::numeric_limits<double>::infinity();
    for (const auto& e : result.evaluations) {
      if (e.ok && !e.infeasible) b = std::min(b, e.cost);
    }
    return b;
  };
  Vec center = space.ToUnit(space.start);
  auto evaluate = [&](std::vector<Vec> unit_points) {
    const int room = options.max_evaluations - static_cast<int>(result.evaluations.size());
    if (static_cast<int>(unit_points.size()) > room) unit_points.resize(std::max(0, room));
    std::vector<Vec> xs;
    for (const Vec& u : unit_points) xs.push_back(space.FromUnit(u));
    int reused = 0;
    std::vector<Evaluation> batch =
        options.batch ? options.batch(xs, seeds, store, &reused)
                      : EvaluateBatch(xs, seeds, cost, store, options.threads, &reused);
    result.reused_evaluations += reused;
    for (auto& e : batch) {
      e.index = static_cast<int>(result.evaluations.size());
      result.evaluations.push_back(std::move(e));
    }
    if (progress) {
      progress({static_cast<int>(result.evaluations.size()), options.max_evaluations,
                best_cost(), space.FromUnit(center), elapsed()});
    }
  };

  double radius = options.initial_radius;
  evaluate(InitialDesign(center, radius));

  std::mt19937_64 rng(options.design_seed);
  int iteration = 0;
  int converged_at = -1;  // evaluations done when the radius reached min_radius
  auto infeasible_points = [&] {
    std::vector<Vec> q;
    for (const auto& e : result.evaluations) {
      // A failed evaluation (its weighted metrics cannot be computed) bounds
      // the search as a fall does: the models never see either.
      if (e.infeasible || !e.ok) q.push_back(space.ToUnit(e.x));
    }
    return q;
  };
  result.stop_reason = "evaluation budget reached";
  while (static_cast<int>(result.evaluations.size()) < options.max_evaluations) {
    if (elapsed() > options.wall_time_budget_s) {
      result.stop_reason = "wall-time budget reached";
      break;
    }
    if (radius < options.min_radius) {
      // Converged in the trust-region sense; the rest of the budget samples
      // around the optimum (no nearer than kMinGeometryOffset), which
      // sharpens the noise-averaging model.
      if (!result.converged) converged_at = static_cast<int>(result.evaluations.size());
      result.converged = true;
      radius = options.min_radius;
    }
    ++iteration;
    TrustRegionIteration it;
    it.iteration = iteration;
    it.radius = radius;
    it.center_x = space.FromUnit(center);

    SubProblem sp = FitModels(space, result.evaluations, constraints, center, radius);
    Vec lo, hi;
    TrustBox(center, radius, &lo, &hi);
    std::vector<Vec> batch;
    if (!sp.ok) {
      // Too few usable points (failures): add geometry points in the box.
      std::uniform_real_distribution<double> uni(0.0, 1.0);
      for (int k = 0; k < 1 + options.extra_points_per_iteration; ++k) {
        Vec p(center.size());
        for (size_t i = 0; i < p.size(); ++i) p[i] = lo[i] + uni(rng) * (hi[i] - lo[i]);
        batch.push_back(p);
      }
      it.ipopt_status = "model not identifiable: geometry points added";
      evaluate(batch);
      radius *= 0.75;
      result.iterations.push_back(it);
      continue;
    }
    it.model_value = sp.objective.Value(center);
    it.model_noise = sp.objective.residual_rms();
    const SmoothNlpResult nlp =
        SolveSubProblem(sp, constraints, center, lo, hi, infeasible_points());
    it.ipopt_status = nlp.status_text;
    result.ipopt_status = nlp.status_text;
    result.ipopt_converged = nlp.converged;
    const Vec candidate = nlp.u;
    const double step = InfNorm(candidate, center);

    // With common random numbers a point already evaluated would return the
    // very same cost, and one within kNearPointTolerance nearly the same:
    // asking for it spends budget on no information (a search resting at its
    // centre re-asked it every iteration). Such points are skipped; the
    // geometry points around the candidate, or one point drawn in the trust
    // box, are asked instead.
    auto evaluated = [&](const Vec& u) {
      for (const auto& e : result.evaluations) {
        if (InfNorm(space.ToUnit(e.x), u) < kNearPointTolerance) return true;
      }
      for (const Vec& q : batch) {
        if (InfNorm(q, u) < kNearPointTolerance) return true;
      }
      return false;
    };
    if (!evaluated(candidate)) batch.push_back(candidate);
    // Geometry points ±offset per axis (random signs) around the candidate,
    // each with its mirror image once the radius is at its minimum, so that
    // the points resting around the optimum balance each other.
    const double offset = std::max(0.5 * radius, kMinGeometryOffset);
    const bool mirrored = radius <= options.min_radius;
    std::bernoulli_distribution coin(0.5);
    for (int k = 0; k < options.extra_points_per_iteration; ++k) {
      Vec p = candidate, m = candidate;
      for (size_t i = 0; i < p.size(); ++i) {
        const double d = (coin(rng) ? 1.0 : -1.0) * offset;
        p[i] = std::clamp(candidate[i] + d, 0.0, 1.0);
        m[i] = std::clamp(candidate[i] - d, 0.0, 1.0);
      }
      if (!evaluated(p)) batch.push_back(p);
      if (mirrored && !evaluated(m)) batch.push_back(m);
    }
    // With more than two points per iteration, those skipped above (a sign
    // pattern repeated — there are 2^n —, or a candidate already asked) are
    // drawn in the trust box instead, so that parallel_candidates points
    // keep that many workers busy.
    const size_t wanted = 1 + static_cast<size_t>(options.extra_points_per_iteration);
    if (options.extra_points_per_iteration >= 2) {
      std::uniform_real_distribution<double> uni(0.0, 1.0);
      for (size_t tries = 0; batch.size() < wanted && tries < 8 * wanted; ++tries) {
        Vec q(center.size());
        for (size_t i = 0; i < q.size(); ++i) q[i] = lo[i] + uni(rng) * (hi[i] - lo[i]);
        if (!evaluated(q)) batch.push_back(q);
      }
    }
    if (batch.empty()) {
      std::uniform_real_distribution<double> uni(0.0, 1.0);
      Vec p(center.size());
      for (size_t i = 0; i < p.size(); ++i) p[i] = lo[i] + uni(rng) * (hi[i] - lo[i]);
      batch.push_back(p);
    }
    evaluate(batch);

    const SubProblem refit = FitModels(space, result.evaluations, constraints, candidate, radius);
    const bool better = refit.ok && refit.objective.Value(candidate) < refit.objective.Value(center);
    // The models never see an infeasible or failed point (a fall, or metrics
    // that cannot be computed), so they would accept a step onto one: the evaluation itself refuses it, and the radius shrinks. A
    // candidate not asked because an earlier point lies within
    // kNearPointTolerance is judged by that point.
    bool candidate_infeasible = false;
    for (const auto& e : result.evaluations) {
      if ((e.infeasible || !e.ok) && InfNorm(space.ToUnit(e.x), candidate) < kNearPointTolerance) {
        candidate_infeasible = true;
      }
    }
    it.accepted = better && step > 1e-9 && !candidate_infeasible;
    if (it.accepted) {
      center = candidate;
      // A step to the trust boundary suggests the optimum lies further out.
      if (step >= 0.99 * radius) {
        radius = std::min(options.max_radius, 2.0 * radius);
      } else {
        radius = std::max(0.5 * radius, std::min(radius, 2.0 * step));
      }
    } else {
      radius *= 0.5;
    }
    result.iterations.push_back(it);
  }

  if (result.stop_reason == "evaluation budget reached" && result.converged) {
    result.stop_reason += "; trust radius at min_radius since evaluation " +
                          std::to_string(converged_at);
  }
  // The answer is the final model's minimiser, not the luckiest noisy sample,
  // searched no farther than halfway from the (feasible) centre to any
  // infeasible evaluation (HalfwayPlanes) and to the nearest one: the models
  // know nothing of the cliff, and a minimiser extrapolated past the last
  // feasible point would step off it.
  // The final box is no smaller than the geometry points' spread, over
  // which the model has averaged the noise, and no larger than the box the
  // feasible evaluations in it span: the answer is never extrapolated past
  // what was measured (a cliff nobody stepped on yet may lie beyond).
  const std::vector<Vec> infeasible = infeasible_points();
  double final_radius = std::max(radius, kMinGeometryOffset);
  for (const Vec& q : infeasible) final_radius = std::min(final_radius, 0.5 * InfNorm(q, center));
  Vec final_lo, final_hi;
  TrustBox(center, final_radius, &final_lo, &final_hi);
  Vec seen_lo = center, seen_hi = center;
  for (const auto& e : result.evaluations) {
    if (!e.ok || e.infeasible) continue;
    const Vec u = space.ToUnit(e.x);
    bool inside = true;
    for (size_t i = 0; i < u.size(); ++i) inside = inside && u[i] >= final_lo[i] && u[i] <= final_hi[i];
    if (!inside) continue;
    for (size_t i = 0; i < u.size(); ++i) {
      seen_lo[i] = std::min(seen_lo[i], u[i]);
      seen_hi[i] = std::max(seen_hi[i], u[i]);
    }
  }
  const double final_fit_radius = std::max(radius, options.min_radius);
  const SubProblem quadratic_sp =
      FitModels(space, result.evaluations, constraints, center, final_fit_radius);
  if (quadratic_sp.ok) {
    SmoothNlpResult nlp =
        SolveSubProblem(quadratic_sp, constraints, center, seen_lo, seen_hi, infeasible);
    double noise = quadratic_sp.objective.residual_rms();
    const SubProblem chosen_sp = FitModels(space, result.evaluations, constraints, center,
                                           final_fit_radius, /*final_answer=*/true);
    if (chosen_sp.ok && chosen_sp.objective.terms() != QuadraticModel::Terms::kQuadratic) {
      const SmoothNlpResult alt =
          SolveSubProblem(chosen_sp, constraints, center, seen_lo, seen_hi, infeasible);
      const std::string why =
          FinalAnswerRefused(center, final_fit_radius, options.min_radius, infeasible, nlp,
                             chosen_sp.objective, alt);
      if (why.empty()) {
        nlp = alt;
        noise = chosen_sp.objective.residual_rms();
      }
      result.final_model = why.empty() ? chosen_sp.objective.terms_name() : "quadratic";
      result.final_model_note = why;
    }
    result.x = space.FromUnit(nlp.u);
    result.predicted_cost = nlp.objective;
    result.model_noise = noise;
    result.ipopt_status = nlp.status_text;
    result.ipopt_converged = nlp.converged;
  } else {
    double b = std::numeric_limits<double>::infinity();
    result.x = space.FromUnit(center);
    for (const auto& e : result.evaluations) {
      if (e.ok && !e.infeasible && e.cost < b) {
        b = e.cost;
        result.x = e.x;
      }
    }
    result.predicted_cost = b;
    result.stop_reason += "; final model not identifiable, best evaluated point returned";
  }
  return result;
}

}  // namespace ankletune::tuning
