#include "tuning/trust_region.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "tuning/smooth_nlp.h"
#include "tuning/synthetic_cost.h"

namespace ankletune::tuning {
namespace {

// The admittance tuning space: K_d [N·m/deg], K [-], B_d [N·m·s/deg].
ParameterSpace AdmittanceSpace() {
  ParameterSpace s;
  s.names = {"K_d_nm_per_deg", "K", "B_d_nms_per_deg"};
  s.lower = {5.0, 0.0, 0.0};
  s.upper = {25.0, 1.0, 0.05};
  s.start = {15.0, 0.45, 0.0};
  return s;
}

SyntheticCostOptions NoisyBowl(const ParameterSpace& s, double noise_sd) {
  SyntheticCostOptions o;
  o.optimum = {18.3, 0.62, 0.021};
  o.range = {s.upper[0] - s.lower[0], s.upper[1] - s.lower[1], s.upper[2] - s.lower[2]};
  o.curvature = {4.0, 3.0, 2.0};
  o.cross = 1.0;
  o.noise_sd = noise_sd;
  return o;
}

// Largest error as a fraction of each variable's range.
double RangeError(const ParameterSpace& s, const std::vector<double>& x,
                  const std::vector<double>& truth) {
  double worst = 0.0;
  for (size_t i = 0; i < x.size(); ++i) {
    worst = std::max(worst, std::abs(x[i] - truth[i]) / (s.upper[i] - s.lower[i]));
  }
  return worst;
}

constexpr double kNoiseSd = 0.002;          // cost units; the bowl rises ~0.1 over 15 % of range
constexpr double kRangeTolerance = 0.01;    // 1 % of each variable's range
constexpr int kEvaluationBudget = 40;

// With common random numbers a point asked twice returns the same cost, so
// the search must never ask one twice. The optimum here lies beyond the
// upper corner of the box: every sub-problem's minimiser is that corner, the
// search rests there, and it must still spend its budget on new points.
TEST(TrustRegionTest, NeverAsksAPointTwice) {
  const ParameterSpace space = AdmittanceSpace();
  SyntheticCostOptions bowl = NoisyBowl(space, kNoiseSd);
  bowl.optimum = {30.0, 1.4, 0.08};
  TrustRegionOptions options;
  options.max_evaluations = kEvaluationBudget;
  EvaluationStore store;
  const TrustRegionResult r =
      MinimizeNoisyCost(space, MakeSyntheticCost(bowl), {11}, {}, options, &store);
  ASSERT_EQ(static_cast<int>(r.evaluations.size()), kEvaluationBudget);
  for (size_t i = 0; i < r.evaluations.size(); ++i) {
    for (size_t j = i + 1; j < r.evaluations.size(); ++j) {
      EXPECT_GT(RangeError(space, r.evaluations[i].x, r.evaluations[j].x), 1e-9)
          << "evaluations " << i << " and " << j << " ask the same point";
    }
  }
  EXPECT_LE(RangeError(space, r.x, space.upper), kRangeTolerance);
}

// A point within 1e-3 (scaled) of an earlier one costs a rollout and, with
// common random numbers, tells nothing new; Ipopt often returns points just
// inside a box corner already asked. At the walker's noise (σ 0.05 on a bowl
// that rises ~1 over the range) the search used to spend 5-13 of 40
// evaluations so.
TEST(TrustRegionTest, NeverAsksAPointNearAnEarlierOne) {
  const ParameterSpace space = AdmittanceSpace();
  const CostFunction cost = MakeSyntheticCost(NoisyBowl(space, 0.05));
  TrustRegionOptions options;
  options.max_evaluations = kEvaluationBudget;
  for (uint64_t seed : {11u, 21u, 31u}) {
    EvaluationStore store;
    const TrustRegionResult r = MinimizeNoisyCost(space, cost, {seed}, {}, options, &store);
    for (size_t i = 0; i < r.evaluations.size(); ++i) {
      for (size_t j = i + 1; j < r.evaluations.size(); ++j) {
        EXPECT_GE(RangeError(space, r.evaluations[i].x, r.evaluations[j].x), 1e-3)
            << "seed " << seed << ": evaluations " << i << " and " << j;
      }
    }
  }
}

// The first design is the centre and the 2n axial points; corner points
// (2^n more) took 15 of a budget of 20 with three variables, leaving the
// search two iterations.
TEST(TrustRegionTest, FirstDesignLeavesMostOfASmallBudgetToTheSearch) {
  const ParameterSpace space = AdmittanceSpace();
  const CostFunction cost = MakeSyntheticCost(NoisyBowl(space, kNoiseSd));
  TrustRegionOptions options;
  options.max_evaluations = 20;
  EvaluationStore store;
  const TrustRegionResult r = MinimizeNoisyCost(space, cost, {11}, {}, options, &store);
  ASSERT_EQ(r.evaluations.size(), 20u);
  EXPECT_GE(r.iterations.size(), 5u);
  // The 1 + 2n design differs from the start in one variable at a time.
  for (size_t k = 1; k < 7; ++k) {
    int moved = 0;
    for (size_t i = 0; i < 3; ++i) moved += r.evaluations[k].x[i] != r.evaluations[0].x[i];
    EXPECT_EQ(moved, 1) << "design point " << k;
  }
}

// A noise-free bowl: the radius reaches min_radius well inside the budget,
// and the stop reason says that the budget, not convergence, ended the run.
TEST(TrustRegionTest, StopReasonNamesTheBudgetWhenTheBudgetIsSpent) {
  const ParameterSpace space = AdmittanceSpace();
  TrustRegionOptions options;
  options.max_evaluations = 60;
  const TrustRegionResult r = MinimizeNoisyCost(
      space, MakeSyntheticCost(NoisyBowl(space, 0.0)), {1}, {}, options, nullptr);
  ASSERT_EQ(r.evaluations.size(), 60u);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.stop_reason.rfind("evaluation budget reached; trust radius at min_radius since "
                                "evaluation ", 0),
            0u)
      << r.stop_reason;
}

// A walker that falls returns the fall penalty, a cliff rather than a high
// point of a smooth cost. Here every K_d above 19.5 N·m/deg (1.2 above the
// optimum) "falls": cost 100 and marked infeasible. Fitted through, the
// cliff bends the local quadratic and the search ends far from the optimum;
// kept out of the models (and a step onto it refused), it does not.
TEST(TrustRegionTest, InfeasiblePointsDoNotBendTheModel) {
  const ParameterSpace space = AdmittanceSpace();
  const SyntheticCostOptions bowl = NoisyBowl(space, kNoiseSd);
  const CostFunction smooth = MakeSyntheticCost(bowl);
  constexpr double kCliffKd = 19.5, kFallCost = 100.0;
  const CostFunction cost = [&](const std::vector<double>& x, const std::vector<uint64_t>& s) {
    Evaluation e = smooth(x, s);
    if (x[0] > kCliffKd) {
      e.cost = kFallCost;
      e.infeasible = true;
    }
    return e;
  };
  // Evaluations on the cliff inform no model, so the same budget buys fewer
  // model points: 2 % of the range (without the fix: 32 %).
  constexpr double kCliffRangeTolerance = 0.02;
  TrustRegionOptions options;
  options.max_evaluations = kEvaluationBudget;
  int cliff_points = 0;
  for (uint64_t seed : {11u, 21u, 31u, 41u}) {
    EvaluationStore store;
    const TrustRegionResult r = MinimizeNoisyCost(space, cost, {seed}, {}, options, &store);
    for (const Evaluation& e : r.evaluations) cliff_points += e.infeasible ? 1 : 0;
    EXPECT_LE(RangeError(space, r.x, bowl.optimum), kCliffRangeTolerance)
        << "seed " << seed << ": K_d " << r.x[0] << " K " << r.x[1] << " B_d " << r.x[2];
    EXPECT_LE(r.x[0], kCliffKd);
  }
  EXPECT_GT(cliff_points, 0) << "the search never met the cliff: the test tests nothing";
}

TEST(TrustRegionTest, FindsKnownOptimumOfNoisyCostWithin40Evaluations) {
  const ParameterSpace space = AdmittanceSpace();
  const SyntheticCostOptions bowl = NoisyBowl(space, kNoiseSd);
  TrustRegionOptions options;
  options.max_evaluations = kEvaluationBudget;
  // Several noise realisations: the result must not hinge on a lucky one.
  for (uint64_t seed : {11u, 21u, 31u, 41u, 51u, 61u, 71u, 81u}) {
    EvaluationStore store;
    const TrustRegionResult r =
        MinimizeNoisyCost(space, MakeSyntheticCost(bowl), {seed}, {}, options, &store);
    EXPECT_LE(static_cast<int>(r.evaluations.size()), kEvaluationBudget);
    EXPECT_LE(RangeError(space, r.x, bowl.optimum), kRangeTolerance)
        << "seed " << seed << ": K_d " << r.x[0] << " K " << r.x[1] << " B_d " << r.x[2]
        << " (" << r.stop_reason << ")";
  }
}

// The same cost handed to Ipopt with finite-difference gradients of the raw
// noisy function: the gradient is noise/h, and the result is far off.
TEST(TrustRegionTest, RawFiniteDifferencesFailOnTheSameNoise) {
  const ParameterSpace space = AdmittanceSpace();
  const SyntheticCostOptions bowl = NoisyBowl(space, kNoiseSd);
  const CostFunction cost = MakeSyntheticCost(bowl);
  const std::vector<uint64_t> seeds{11, 12};
  auto f_unit = [&](const std::vector<double>& u) { return cost(space.FromUnit(u), seeds).cost; };
  constexpr double kStep = 1e-4;
  SmoothFunction f{f_unit, [&](const std::vector<double>& u) {
                     std::vector<double> g(u.size());
                     for (size_t i = 0; i < u.size(); ++i) {
                       std::vector<double> a = u, b = u;
                       a[i] += kStep;
                       b[i] -= kStep;
                       g[i] = (f_unit(a) - f_unit(b)) / (2 * kStep);
                     }
                     return g;
                   }};
  const SmoothNlpResult r =
      MinimizeSmooth(f, {}, {0, 0, 0}, {1, 1, 1}, space.ToUnit(space.start));
  const double err = RangeError(space, space.FromUnit(r.u), bowl.optimum);
  EXPECT_GT(err, 5 * kRangeTolerance) << "finite differences unexpectedly coped ("
                                      << r.status_text << ")";
}

TEST(TrustRegionTest, NoiseFreeQuadraticConvergesToItsMinimum) {
  const ParameterSpace space = AdmittanceSpace();
  const SyntheticCostOptions bowl = NoisyBowl(space, 0.0);
  TrustRegionOptions options;
  options.max_evaluations = 60;
  const TrustRegionResult r =
      MinimizeNoisyCost(space, MakeSyntheticCost(bowl), {1}, {}, options, nullptr);
  EXPECT_LE(RangeError(space, r.x, bowl.optimum), 1e-4);
}

TEST(TrustRegionTest, MetricConstraintKeepsTheOptimumFeasible) {
  // Constrain the noise-free cost's first variable through a metric:
  // K_d ≤ 12 although the unconstrained optimum is 18.3.
  const ParameterSpace space = AdmittanceSpace();
  const CostFunction base = MakeSyntheticCost(NoisyBowl(space, 0.0));
  CostFunction cost = [&](const std::vector<double>& x, const std::vector<uint64_t>& s) {
    Evaluation e = base(x, s);
    e.metrics["k_d"] = x[0];
    return e;
  };
  TrustRegionOptions options;
  options.max_evaluations = 60;
  const TrustRegionResult r =
      MinimizeNoisyCost(space, cost, {1}, {{"k_d", -INFINITY, 12.0}}, options, nullptr);
  EXPECT_LE(r.x[0], 12.0 + 1e-5);
  EXPECT_NEAR(r.x[0], 12.0, 0.05);
}

TEST(TrustRegionTest, InvalidSpaceIsRefusedWithTheVariableName) {
  ParameterSpace s = AdmittanceSpace();
  s.lower[1] = s.upper[1];
  try {
    MinimizeNoisyCost(s, MakeSyntheticCost(NoisyBowl(AdmittanceSpace(), 0)), {1}, {}, {},
                      nullptr);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'K'"), std::string::npos) << e.what();
  }
}

// A job interrupted after some evaluations and resumed from its store ends
// where an uninterrupted job ends, without re-running finished evaluations.
TEST(TrustRegionTest, ResumedRunEqualsUninterruptedRun) {
  namespace fs = std::filesystem;
  const ParameterSpace space = AdmittanceSpace();
  const CostFunction cost = MakeSyntheticCost(NoisyBowl(space, kNoiseSd));
  TrustRegionOptions options;
  options.max_evaluations = kEvaluationBudget;
  options.threads = 2;
  const TrustRegionResult whole = MinimizeNoisyCost(space, cost, {3}, {}, options, nullptr);

  const fs::path dir = fs::temp_directory_path() / "ankletune_tr_resume";
  fs::remove_all(dir);
  int calls = 0;
  struct Killed {};
  CostFunction dying = [&](const std::vector<double>& x, const std::vector<uint64_t>& s) {
    if (++calls > 17) throw Killed{};  // not std::exception: escapes like a kill
    return cost(x, s);
  };
  options.threads = 1;
  {
    EvaluationStore store(dir, false);
    EXPECT_THROW(MinimizeNoisyCost(space, dying, {3}, {}, options, &store), Killed);
  }
  int resumed_calls = 0;
  CostFunction counting = [&](const std::vector<double>& x, const std::vector<uint64_t>& s) {
    ++resumed_calls;
    return cost(x, s);
  };
  EvaluationStore store(dir, true);
  EXPECT_EQ(store.loaded_from_disk(), 17u);
  const TrustRegionResult resumed = MinimizeNoisyCost(space, counting, {3}, {}, options, &store);
  EXPECT_EQ(resumed.reused_evaluations, 17);
  EXPECT_EQ(resumed_calls, static_cast<int>(resumed.evaluations.size()) - 17);
  ASSERT_EQ(resumed.x.size(), whole.x.size());
  for (size_t i = 0; i < whole.x.size(); ++i) EXPECT_EQ(resumed.x[i], whole.x[i]);
  EXPECT_THROW(EvaluationStore(dir, false), std::exception);  // refuses to overwrite
}

}  // namespace
}  // namespace ankletune::tuning
