// Regression guard of the search on the walker-shaped synthetic problems
// (tuning/synthetic_problems.h), scored against their known optima: the
// median regret at 40 rollouts (one seed per evaluation, σ 0.05 hash noise,
// the first 7 noise streams of bench/tuning_optimiser_comparison_bench,
// seed key 23) may not grow more than 20 % above the figure recorded here,
// and no returned point may fall. 35 runs of 40 evaluations: seconds. The
// full comparison with NLopt and CMA-ES, 20 streams and three budgets, is in
// BENCHMARKS.md.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "tuning/synthetic_problems.h"
#include "tuning/trust_region.h"
#include "tuning/tuning_seeds.h"

namespace ankletune::tuning {
namespace {

constexpr int kStreams = 7;
constexpr double kAllowedGrowth = 1.2;
constexpr uint64_t kSeedKey = 23;  // the bench's default --seed-key

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// Stream s evaluates every point on the same `seeds` seeds, 64 s … of the
// key's list (the bench's StreamSeeds), with budget / seeds evaluations.
std::vector<double> RunStreams(const SyntheticProblem& p, const SyntheticNoiseOptions& noise,
                               int budget, int seeds, int* falls) {
  std::vector<double> regrets;
  const CostFunction cost = MakeProblemCost(p, noise);
  TrustRegionOptions o;
  o.max_evaluations = budget / seeds;
  for (int s = 0; s < kStreams; ++s) {
    EvaluationStore store;
    const TrustRegionResult r =
        MinimizeNoisyCost(p.space, cost, DrawTuningSeeds(kSeedKey, seeds, 64 * s), {}, o, &store);
    regrets.push_back(Regret(p, r.x));
    if (p.infeasible(p.space.ToUnit(r.x))) ++*falls;
  }
  return regrets;
}

// Medians of this search (hash noise, σ 0.05, 40 rollouts, streams 0-6;
// the same runs as BENCHMARKS.md's table; its final answer's model chosen
// among the quadratic, the diagonal-Hessian quadratic and the cubic by
// Schwarz's criterion). Measured against them: the search whose final model
// is always the quadratic gives valley2 0.004061, bowl3 0.001122, bound3
// 0.001357, cliff3 0.004917, valley5 0.007147 (bound3 1.27×, valley5 1.47×
// the record: fails); with min_radius 0.01 as well, 0.0055, 0.0022, 0.0034,
// 0.0114, 0.0172; the search before its noise-averaging geometry and 1 + 2n
// first design gives 0.0116, 0.0078, 0.0080, 0.0232 (one answer fell),
// 0.0095, and one answer under smooth noise below fell. Each fails here.
// (bowl3's record rose from 0.001122: on these 7 streams the diagonal model
// lands farther; over 20 streams its median is 0.0016 either way.)
const std::map<std::string, double> kRecordedMedianRegret = {
    {"valley2", 0.004058}, {"bowl3", 0.001944}, {"bound3", 0.001067},
    {"cliff3", 0.004856},  {"valley5", 0.004871}};

TEST(SearchRegressionTest, MedianRegretAt40RolloutsHoldsItsRecord) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    int falls = 0;
    const double median = Median(RunStreams(p, SyntheticNoiseOptions{}, 40, 1, &falls));
    const double record = kRecordedMedianRegret.at(p.name);
    EXPECT_LE(median, kAllowedGrowth * record) << p.name << ": median regret " << median;
    EXPECT_EQ(falls, 0) << p.name;
  }
}

// The curved valley under smooth noise at 80 rollouts as the bench spends
// them (4 seeds × 20 evaluations, streams 0-6): the final answer's model
// takes the cubic terms there, which remove the quadratic's offset from the
// valley floor (u1 0.47-0.48 against 0.45). Recorded: the median of this
// search over the 7 streams. Measured against it, the search whose final
// model is always the quadratic gives 0.005144 (5.3× the record), and the
// cubic without its ridge, taken from 5 rollouts per coefficient, 0.001885
// (1.9×): both fail here.
constexpr double kRecordedValleySmooth80 = 0.000978;

TEST(SearchRegressionTest, CurvedValleyUnderSmoothNoiseAt80RolloutsHoldsItsRecord) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    if (p.name != "valley2") continue;
    SyntheticNoiseOptions noise;
    noise.correlation = 0.2;
    int falls = 0;
    const double median = Median(RunStreams(p, noise, 80, 4, &falls));
    EXPECT_LE(median, kAllowedGrowth * kRecordedValleySmooth80) << "median regret " << median;
    EXPECT_EQ(falls, 0);
  }
}

// Smooth noise (correlated over 0.2 of the range, as a simulator's common
// random numbers make it) at 80 rollouts as the bench spends them (4 seeds ×
// 20 evaluations) on the problem with the fall cliff: the returned point
// never falls (before the halfway planes and the span of the feasible
// evaluations bounded the answer, 2 of 10 fell).
TEST(SearchRegressionTest, ReturnedPointNeverFallsUnderSmoothNoise) {
  for (const SyntheticProblem& p : WalkerShapedProblems()) {
    if (p.name != "cliff3") continue;
    SyntheticNoiseOptions noise;
    noise.correlation = 0.2;
    for (int seeds : {1, 4}) {
      int falls = 0;
      RunStreams(p, noise, 20 * seeds, seeds, &falls);
      EXPECT_EQ(falls, 0) << seeds << " seeds per evaluation";
    }
  }
}

// The 30 evaluations of each walker job of SimulatedTuning (K_d, K, B_d, 2
// seeds per evaluation, stride normalisation, λ_L unweighted), in the order
// the search asked them: K_d, K, B_d, cost, peak motor power [W] (the job's
// constraint ≤ 250 W), fell on a tuning seed (cost: the penalty). Replayed
// here, the search asks the same points and its final answer is computed
// without a rollout. Measured on each job's 3 fresh seeds on the walker:
// - 63 kN/m (no tuning evaluation fell): the minimiser of the diagonal-
//   Hessian quadratic that Schwarz's criterion preferred, (25, 0.566,
//   0.0104), fell on 1 of 3 (cost 36.3 against TC 3.00, AC20 3.06); the full
//   quadratic's, (25, 0.739, 0), fell on none and beat TC and AC10/15/20
//   (2.78 against 3.00, 3.35, 3.28, 3.06). The two lie 0.29 of K's range
//   apart where the cost is flat within the noise (the diagonal model gains
//   0.017 ± 0.087 over the quadratic's answer).
// - 25 kN/m (7 of 30 fell, from K_d ≈ 21.3 on): the diagonal model's
//   (20.44, 0.304, 0), 0.04 of K's range from the quadratic's and 0.09 from
//   a tuning fall, fell on a fresh seed (cost 36.0); the quadratic's,
//   (20.49, 0.328, 0), fell on none and beat TC and AC10/15/20 (2.73
//   against 3.00, 3.19, 3.09; AC20 fell on a fresh seed, 36.2).
constexpr double kWalker63Evaluations[][6] = {
    {15, 0.45000000000000001, 0, 3.3250965817927249, 250, 0},
    {10, 0.45000000000000001, 0, 3.5392348108211222, 111.80099028572843, 0},
    {20, 0.45000000000000001, 0, 3.2420220050916257, 250, 0},
    {15, 0.29999999999999999, 0, 3.2869093208585327, 213.12446946724356, 0},
    {15, 0.60000000000000009, 0, 3.3290414501109065, 224.89551579209206, 0},
    {15, 0.45000000000000001, 0.025000000000000001, 3.3022551762788228, 218.54467205954677, 0},
    {15, 0.45000000000000001, 0.050000000000000003, 3.3004305999945176, 245.96931465692217, 0},
    {20, 0.29999999999999999, 0.039670403696904395, 3.2901141303251995, 243.79497618944725, 0},
    {17.5, 0.22499999999999998, 0.052170403696904399, 3.3405469182405736, 240.07712980697852, 0},
    {17.5, 0.375, 0.01592542544288145, 3.2354963820897837, 228.38769670400359, 0},
    {15.5, 0.435, 0.025925425442881452, 3.2746323111106856, 246.92637212658781, 0},
    {22.5, 0.22499999999999998, 0, 3.2203187632583012, 250.00000000000003, 0},
    {20, 0.20000000000000001, 0.012500000000000001, 3.2006190332819924, 243.5855748539563, 0},
    {19.003732761693144, 0.20000000000000001, 0, 3.2248233849421606, 250, 0},
    {14.003732761693142, 0.20000000000000001, 0, 3.4347141057978092, 194.41438520619721, 0},
    {21.296516207691283, 0.21859733281194493, 0.0035093052408693344, 3.1907509532035676, 250.00000000000003, 0},
    {23.796516207691283, 0.29359733281194494, 0, 3.0882167989747034, 250.00000000000003, 0},
    {25, 0.34771232546111114, 0, 2.9699347383506387, 250.00000000000003, 0},
    {25, 0.28771232546111114, 0, 2.9412810514673047, 250.00000000000003, 0},
    {25, 0.5, 0, 2.950225751504254, 250.00000000000003, 0},
    {22.5, 0.57500000000000007, 0, 3.1031213865408787, 250.00000000000003, 0},
    {25, 0.544801599022534, 0, 2.5184055835278505, 250.00000000000003, 0},
    {25, 0.69480159902253402, 0.025000000000000001, 3.1759695065514508, 250.00000000000003, 0},
    {25, 0.69480159902253402, 0, 3.1477819063374293, 250.00000000000003, 0},
    {25, 0.76980159902253398, 0.012500000000000001, 2.5433416753982714, 250.00000000000003, 0},
    {25, 0.80000000000000004, 0, 2.9991948618525659, 250.00000000000003, 0},
    {25, 0.65000000000000013, 0, 3.0694660212615275, 250.00000000000003, 0},
    {25, 0.73466639308945814, 0.0094705030493465112, 3.0491014779663193, 250.00000000000003, 0},
    {22.5, 0.80000000000000004, 0.021970503049346512, 3.1196611166559061, 250.00000000000003, 0},
    {25, 0.57270792681568383, 0.0078810368679328724, 3.0931541214903793, 250.00000000000003, 0},
};
constexpr double kWalker25Evaluations[][6] = {
    {15, 0.45000000000000001, 0, 2.9953968755376175, 223.25593758869996, 0},
    {10, 0.45000000000000001, 0, 2.9462784293587005, 131.36088488166308, 0},
    {20, 0.45000000000000001, 0, 52.849014407253222, 250.00000000000003, 1},
    {15, 0.29999999999999999, 0, 2.8842916680214987, 250.00000000000003, 0},
    {15, 0.60000000000000009, 0, 2.8916384126187449, 233.14205380218431, 0},
    {15, 0.45000000000000001, 0.025000000000000001, 2.9216969201984293, 224.19791035738018, 0},
    {15, 0.45000000000000001, 0.050000000000000003, 3.0064626539051491, 250, 0},
    {17.543853041528582, 0.58479036086779335, 0.0058707140517259065, 2.8501277472484317, 250.00000000000003, 0},
    {18.919131767124764, 0.34238146896113608, 0.0027546579251971526, 2.6249645909407602, 250.00000000000003, 0},
    {17.500000799841295, 0.35158314134327256, 0.016879623854951301, 2.837552826554274, 226.89018983695888, 0},
    {15.500000799841295, 0.29158314134327257, 0.026879623854951303, 2.9084304005403991, 202.51512963019886, 0},
    {21.250000799841295, 0.23908314134327255, 0.0085316236863990699, 52.726952013227596, 250.00000000000003, 1},
    {19.250000799841295, 0.20000000000000001, 0, 2.6915056629184511, 250.00000000000003, 0},
    {19.375000799841295, 0.38072864283616181, 0.0075046238549513009, 52.735395366515306, 250.00000000000003, 1},
    {21.375000799841295, 0.44072864283616181, 0, 2.6929066870148195, 250.00000000000003, 0},
    {18.500000799841295, 0.32158314134327259, 0.011879623854951301, 2.7758501184877411, 250.00000000000003, 0},
    {20.500000799841295, 0.26158314134327254, 0.0018796238549512998, 2.682581325287356, 250.00000000000003, 0},
    {16.500000799841295, 0.38158314134327259, 0.021879623854951305, 2.853584503444881, 250, 0},
    {20.460772124947404, 0.31007007127313846, 0.0018796238549512998, 2.6480707082717987, 250.00000000000003, 0},
    {18.460772124947404, 0.37007007127313851, 0, 2.6223602828736778, 247.44552576084484, 0},
    {22.4607721249474, 0.37007007127313851, 0.011879623854951301, 52.578386289145321, 250.00000000000003, 1},
    {20.498208454952952, 0.32760166787875955, 0, 2.7082767013818576, 250.00000000000003, 0},
    {22.498208454952952, 0.38760166787875949, 0.010000000000000002, 52.457775707550063, 250.00000000000003, 1},
    {20.316160676727257, 0.32718348039948825, 0, 2.6240957011798378, 250.00000000000003, 0},
    {22.316160676727254, 0.26718348039948825, 0, 52.829727607132014, 250.00000000000003, 1},
    {18.309833320095066, 0.3870178121897041, 0.010000000000000002, 3.0247811763243839, 250.00000000000003, 0},
    {21.041591596201791, 0.29718348039948822, 0, 2.7355848816894683, 250.00000000000003, 0},
    {19.041591596201791, 0.35718348039948822, 0, 2.6534098677889748, 250.00000000000003, 0},
    {23.041591596201791, 0.23718348039948822, 0.010000000000000002, 52.66064145669246, 250.00000000000003, 1},
    {20.443290863490361, 0.30447141684281243, 0, 2.8287332184703238, 250.00000000000003, 0},
};

template <size_t N>
TrustRegionResult ReplayWalkerJob(const double (&rows)[N][6], int* unknown) {
  ParameterSpace space;
  space.names = {"K_d_nm_per_deg", "K", "B_d_nms_per_deg"};
  space.lower = {5.0, 0.2, 0.0};
  space.upper = {25.0, 0.8, 0.1};
  space.start = {15.0, 0.45, 0.0};
  const CostFunction cost = [&rows, unknown](const std::vector<double>& x,
                                             const std::vector<uint64_t>&) {
    Evaluation e;
    for (const auto& row : rows) {
      bool same = true;
      for (size_t i = 0; i < 3; ++i) {
        same = same && std::abs(row[i] - x[i]) <= 1e-9 * (1.0 + std::abs(x[i]));
      }
      if (!same) continue;
      e.cost = row[3];
      e.metrics["peak_motor_power_w"] = row[4];
      e.infeasible = row[5] > 0;
      return e;
    }
    ++*unknown;
    e.ok = false;
    e.error = "not recorded";
    return e;
  };
  TrustRegionOptions o;
  o.max_evaluations = static_cast<int>(N);
  EvaluationStore store;
  const std::vector<MetricConstraint> power = {
      {"peak_motor_power_w", -std::numeric_limits<double>::infinity(), 250.0}};
  // Two tuning seeds and the run's salt, as the job passes them.
  return MinimizeNoisyCost(space, cost, {1, 2, 3}, power, o, &store);
}

// Largest distance in fractions of the walker job's ranges.
double WalkerDistance(const std::vector<double>& a, const std::vector<double>& b) {
  const double range[3] = {20.0, 0.6, 0.1};
  double d = 0.0;
  for (size_t i = 0; i < 3; ++i) d = std::max(d, std::abs(a[i] - b[i]) / range[i]);
  return d;
}

TEST(SearchRegressionTest, RecordedWalkerEvaluationsKeepTheAnswerOffTheSetsThatFell) {
  struct Case {
    const char* terrain;
    TrustRegionResult result;
    std::vector<double> fell, walked;
    double apart;  // between the two sets
  };
  int unknown63 = 0, unknown25 = 0;
  const Case cases[] = {
      {"63", ReplayWalkerJob(kWalker63Evaluations, &unknown63), {25.0, 0.566, 0.0104},
       {25.0, 0.739, 0.0}, 0.29},
      {"25", ReplayWalkerJob(kWalker25Evaluations, &unknown25), {20.443, 0.3045, 0.0},
       {20.491, 0.3276, 0.0}, 0.04}};
  ASSERT_EQ(unknown63 + unknown25, 0) << "the search asked a point the walker job did not: its "
                                         "path changed, re-record the evaluations";
  for (const Case& c : cases) {
    const std::vector<double>& x = c.result.x;
    EXPECT_GT(WalkerDistance(x, c.fell), 0.5 * c.apart)
        << c.terrain << " kN/m: K_d " << x[0] << " K " << x[1] << " B_d " << x[2];
    EXPECT_LT(WalkerDistance(x, c.walked), 0.005)
        << c.terrain << " kN/m: K_d " << x[0] << " K " << x[1] << " B_d " << x[2];
  }
}

}  // namespace
}  // namespace ankletune::tuning
