// λ against the embedding dimension (gait/stability.h dimension_sensitivity)
// and one embedding per subject (gait/compare.h ChooseSubjectEmbeddings):
//   - λ at d equals the reported λ; λ at d ± 1 equals what the stability
//     code gives when told to embed at d ± 1 with the same τ (a separate
//     path: the per-direction fixed embedding);
//   - analysis.json carries it when asked, with the largest relative change
//     recomputed here from the three values;
//   - a subject's embedding is the median of its trials' own τ and d.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "datasets/synth/session_generator.h"
#include "gait/analysis.h"
#include "gait/compare.h"
#include "gait/stability.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-12;

const datasets::Session& Session60() {
  static const datasets::Session s = [] {
    datasets::synth::SessionGeneratorOptions o;
    o.strides = 60;
    o.seed = 5;
    return datasets::synth::GenerateSession(o).session;
  }();
  return s;
}

TEST(DimensionSensitivity, LambdaAtNeighbouringDimensionsMatchesAFixedEmbedding) {
  const SessionAnalysis a = RunAnalysis(Session60(), AnalysisOptions{});
  StabilityOptions o;
  o.dimension_sensitivity = true;
  const StabilityResult r = ComputeStability(a, o);
  for (size_t d = 0; d < 3; ++d) {
    ASSERT_TRUE(r.lyapunov[d].result) << r.lyapunov[d].error;
    ASSERT_TRUE(r.lyapunov[d].sensitivity);
    const DimensionSensitivity& s = *r.lyapunov[d].sensitivity;
    const size_t dim = r.lyapunov[d].result->windows.front().dim;
    const size_t tau = r.lyapunov[d].result->windows.front().delay;
    ASSERT_GE(dim, 2u);
    ASSERT_EQ(s.dims, std::vector<size_t>({dim - 1, dim, dim + 1}));
    EXPECT_EQ(s.delay, tau);
    EXPECT_NEAR(s.lambda_s[1], r.lyapunov[d].result->lambda_s.mean, kTolerance);
    for (size_t k : {0u, 2u}) {
      StabilityOptions fixed;
      fixed.delay_per_direction[d] = tau;
      fixed.dim_per_direction[d] = s.dims[k];
      const StabilityResult f = ComputeStability(a, fixed);
      ASSERT_TRUE(f.lyapunov[d].result);
      EXPECT_EQ(f.lyapunov[d].result->windows.front().dim, s.dims[k]);
      EXPECT_NEAR(s.lambda_s[k], f.lyapunov[d].result->lambda_s.mean, 1e-9) << d << " " << k;
      EXPECT_NEAR(s.lambda_l[k], f.lyapunov[d].result->lambda_l.mean, 1e-9) << d << " " << k;
    }
    // The exponents do move with d (else the check says nothing).
    EXPECT_NE(s.lambda_s[0], s.lambda_s[2]);
  }
}

TEST(DimensionSensitivity, AnalysisJsonCarriesItWhenAsked) {
  AnalysisOptions o;
  o.lyapunov_dimension_sensitivity = true;
  const nlohmann::json a = AnalyzeSession(Session60(), o);
  for (const char* d : {"ml", "ap", "vt"}) {
    const nlohmann::json& s = a["lyapunov"][d]["dimension_sensitivity"];
    ASSERT_EQ(s["dims"].size(), 3u) << d;
    const double l0 = s["lambda_s"][0], l1 = s["lambda_s"][1], l2 = s["lambda_s"][2];
    EXPECT_NEAR(l1, a["lyapunov"][d]["lambda_s"]["mean"].get<double>(), kTolerance);
    EXPECT_NEAR(s["max_relative_change_s"].get<double>(),
                std::max(std::fabs(l0 - l1), std::fabs(l2 - l1)) / std::fabs(l1), 1e-12);
  }
  EXPECT_FALSE(AnalyzeSession(Session60(), AnalysisOptions{})["lyapunov"]["ml"].contains("dimension_sensitivity"));
}

Trial FakeTrial(const std::string& subject, size_t delay, size_t dim) {
  Trial t;
  t.subject = subject;
  t.path = subject + "_" + std::to_string(delay) + "_" + std::to_string(dim);
  for (auto& d : t.stability.lyapunov) {
    WindowedLyapunov w;
    LyapunovResult l;
    l.delay = delay;
    l.dim = dim;
    w.windows.push_back(l);
    d.result = w;
  }
  return t;
}

TEST(SubjectEmbedding, MedianOfTheSubjectsTrials) {
  const Trial a = FakeTrial("S1", 10, 5), b = FakeTrial("S1", 14, 6), c = FakeTrial("S1", 12, 8),
              d = FakeTrial("S2", 9, 4), e = FakeTrial("S2", 11, 7);
  const auto m = ChooseSubjectEmbeddings({&a, &b, &c, &d, &e});
  ASSERT_EQ(m.size(), 2u);
  // S1: τ {10, 12, 14} → 12, d {5, 6, 8} → 6; S2 (even count, upper median): τ 11, d 7.
  EXPECT_EQ(m.at("S1").delay[0], 12u);
  EXPECT_EQ(m.at("S1").dim[2], 6u);
  EXPECT_EQ(m.at("S2").delay[1], 11u);
  EXPECT_EQ(m.at("S2").dim[0], 7u);
  EXPECT_EQ(m.at("S1").from_sessions.size(), 3u);
  const StabilityOptions o = WithEmbedding(StabilityOptions{}, m.at("S1"));
  EXPECT_EQ(*o.delay_per_direction[1], 12u);
  EXPECT_EQ(*o.dim_per_direction[1], 6u);
  // Recorded in comparison.json.
  CompareOptions co;
  co.subject_embeddings = m;
  Trial base = FakeTrial("S1", 12, 6);
  const nlohmann::json j = CompareTrials({}, {base}, co);
  EXPECT_EQ(j["embedding"]["choice"], "per_subject");
  EXPECT_EQ(j["embedding"]["subjects"]["S2"]["ap"]["delay"], 11);
  EXPECT_EQ(CompareTrials({}, {base})["embedding"]["choice"], "per_trial");
}

}  // namespace
}  // namespace ankletune::gait
