// Comparison tables from hand-made stability results: deltas, flags,
// rank-sum p, pooled averages, baseline matching and the table layouts.
#include "gait/compare.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include "datasets/input_error.h"
#include "gait/ranksum.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-12;

// A trial whose λ windows are `ls` ± small spread and whose MOS cycles are
// drawn around the given means (mm).
Trial MakeTrial(const std::string& subject, const std::string& controller, double ls,
                double mos_ml_mm, unsigned seed) {
  Trial t;
  t.path = "/data/" + subject + "_" + controller;
  t.subject = subject;
  t.terrain = "63 kN/m";
  t.controller = controller;
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (size_t d = 0; d < 3; ++d) {
    WindowedLyapunov w;
    for (int i = 0; i < 25; ++i) {
      LyapunovResult r;
      r.lambda_s = ls + 0.1 * static_cast<double>(d) + 0.05 * n(rng);
      r.lambda_l = 0.3 + 0.02 * n(rng);
      w.windows.push_back(r);
      w.window_start_stride.push_back(static_cast<size_t>(i));
    }
    t.stability.lyapunov[d].result = w;
  }
  for (size_t s = 0; s < 2; ++s) {
    SideMargins m;
    for (int k = 0; k < 175; ++k) {
      m.ml_m.push_back((mos_ml_mm + 7.0 * n(rng)) * 1e-3);
      m.ap_m.push_back((240.0 + 12.0 * n(rng)) * 1e-3);
      m.ml_signed_m.push_back(m.ml_m.back());
    }
    t.stability.mos[s] = m;
  }
  t.stability.l_m = 0.97;
  return t;
}

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

TEST(Compare, DeltasFlagsAndPValues) {
  const Trial tc1 = MakeTrial("S1", "TC", 7.0, 24.0, 1);
  const Trial tc2 = MakeTrial("S2", "TC", 8.0, 33.0, 2);
  const Trial ac1 = MakeTrial("S1", "AC 15 Nm/deg", 6.5, 30.0, 3);  // better on both
  const Trial ac2 = MakeTrial("S2", "AC 15 Nm/deg", 8.4, 33.0, 4);  // worse λ, same MOS
  const nlohmann::json c = CompareTrials({ac1, ac2}, {tc1, tc2});
  ASSERT_EQ(c["trials"].size(), 4u);  // the baselines are rows too
  const nlohmann::json& r1 = c["trials"][2];
  EXPECT_EQ(r1["session"], ac1.path);
  EXPECT_EQ(r1["baseline"], tc1.path);
  std::vector<double> a, b;
  for (const auto& w : ac1.stability.lyapunov[0].result->windows) a.push_back(w.lambda_s);
  for (const auto& w : tc1.stability.lyapunov[0].result->windows) b.push_back(w.lambda_s);
  EXPECT_NEAR(r1["lyapunov"]["ml"]["delta_lambda_s"].get<double>(), Mean(a) - Mean(b), kTolerance);
  EXPECT_TRUE(r1["lyapunov"]["ml"]["improved_s"].get<bool>());
  EXPECT_FALSE(c["trials"][3]["lyapunov"]["ml"]["improved_s"].get<bool>());

  std::vector<double> x, y;
  for (double v : ac1.stability.mos[0]->ml_m) x.push_back(v * 1e3);
  for (double v : tc1.stability.mos[0]->ml_m) y.push_back(v * 1e3);
  const nlohmann::json& m = r1["mos"]["left"]["ml_mm"];
  EXPECT_NEAR(m["p"].get<double>(), RankSum(x, y).p, kTolerance);
  EXPECT_TRUE(m["significant"].get<bool>());  // 30 vs 24 mm over 175 cycles
  EXPECT_TRUE(m["improved"].get<bool>());
  EXPECT_TRUE(c["trials"][0]["is_baseline"].get<bool>());
  EXPECT_TRUE(c["trials"][0]["mos"]["left"]["ml_mm"]["p"].is_null());
}

TEST(Compare, AveragesPoolAllSubjects) {
  const Trial tc1 = MakeTrial("S1", "TC", 7.0, 24.0, 1);
  const Trial tc2 = MakeTrial("S2", "TC", 8.0, 33.0, 2);
  const Trial ac1 = MakeTrial("S1", "AC 15 Nm/deg", 6.5, 30.0, 3);
  const Trial ac2 = MakeTrial("S2", "AC 15 Nm/deg", 8.4, 33.0, 4);
  const nlohmann::json c = CompareTrials({ac1, ac2}, {tc1, tc2});
  ASSERT_EQ(c["averages"].size(), 2u);
  const nlohmann::json& avg = c["averages"][1];
  EXPECT_EQ(avg["controller"], "AC 15 Nm/deg");
  EXPECT_EQ(avg["n_subjects"], 2);
  std::vector<double> pooled;
  for (const Trial* t : {&ac1, &ac2}) {
    for (const auto& w : t->stability.lyapunov[2].result->windows) pooled.push_back(w.lambda_l);
  }
  const double mean = Mean(pooled);
  double ss = 0;
  for (double v : pooled) ss += (v - mean) * (v - mean);
  EXPECT_NEAR(avg["lyapunov"]["vt"]["lambda_l"]["mean"].get<double>(), mean, kTolerance);
  EXPECT_NEAR(avg["lyapunov"]["vt"]["lambda_l"]["sd"].get<double>(),
              std::sqrt(ss / static_cast<double>(pooled.size() - 1)), kTolerance);
  EXPECT_EQ(avg["mos"]["right"]["ap_mm"]["n"], 350);
}

TEST(Compare, BaselineMatchingAndTables) {
  const Trial tc1 = MakeTrial("S1", "TC", 7.0, 24.0, 1);
  const Trial tc2 = MakeTrial("S2", "TC", 8.0, 33.0, 2);
  Trial other = MakeTrial("S3", "AC 10 Nm/deg", 7.0, 24.0, 5);
  EXPECT_THROW(CompareTrials({other}, {tc1, tc2}), datasets::InputError);
  // A single baseline serves every trial.
  const nlohmann::json c = CompareTrials({other}, {tc1});
  EXPECT_EQ(c["trials"][1]["baseline"], tc1.path);

  Trial ac1 = MakeTrial("S1", "AC 15 Nm/deg", 6.5, 30.0, 3);
  // λ_L a hair below zero must print as 0.00, not -0.00.
  for (auto& w : ac1.stability.lyapunov[0].result->windows) w.lambda_l = -0.001;
  const nlohmann::json d = CompareTrials({ac1}, {tc1});
  const std::string md = CompareMarkdown(d);
  EXPECT_NE(md.find("## Maximum Lyapunov exponents, 63 kN/m: λ_S"), std::string::npos);
  EXPECT_NE(md.find("## Margins of stability, 63 kN/m: MOS_ML"), std::string::npos);
  EXPECT_NE(md.find("| AC 15 Nm/deg | **"), std::string::npos);  // improved λ_S in bold
  EXPECT_NE(md.find("(*)"), std::string::npos);
  EXPECT_EQ(md.find("-0.00"), std::string::npos);
  EXPECT_NE(md.find("**0.00 ± 0.00**"), std::string::npos);
  const std::string csv = CompareCsv(d);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 + 2);  // header, rows, averages
}

TEST(Compare, Labels) {
  datasets::TerrainInfo t;
  EXPECT_EQ(TerrainLabel(t), "rigid");
  t.k_left_n_per_m = t.k_right_n_per_m = 63000.0;
  EXPECT_EQ(TerrainLabel(t), "63 kN/m");
  datasets::ControllerInfo c;
  EXPECT_EQ(ControllerLabel(c), "TC");
  c.kind = datasets::ControllerKind::kAdmittance;
  c.k_d_nm_per_rad = 15.0 * 180.0 / M_PI;
  EXPECT_EQ(ControllerLabel(c), "AC 15 Nm/deg");
}

}  // namespace
}  // namespace ankletune::gait
