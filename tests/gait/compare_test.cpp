// Comparison tables from hand-made stability results: deltas, flags,
// rank-sum p, pooled averages, baseline matching and the table layouts.
#include "gait/compare.h"

#include <gtest/gtest.h>

#include <algorithm>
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

// Two-sided rank-sum p from the textbook formula (midranks, normal
// approximation with tie and continuity corrections), written here
// independently of gait/ranksum.cpp.
double TextbookRankSumP(std::vector<double> x, std::vector<double> y) {
  if (x.size() > y.size()) std::swap(x, y);
  std::vector<double> pooled = x;
  pooled.insert(pooled.end(), y.begin(), y.end());
  double w = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    double less = 0, equal = 0;
    for (double v : pooled) {
      less += v < x[i] ? 1 : 0;
      equal += v == x[i] ? 1 : 0;
    }
    w += less + (equal + 1) / 2;
  }
  std::vector<double> sorted = pooled;
  std::sort(sorted.begin(), sorted.end());
  double ties = 0;
  for (size_t i = 0; i < sorted.size();) {
    size_t j = i;
    while (j < sorted.size() && sorted[j] == sorted[i]) ++j;
    const double t = static_cast<double>(j - i);
    ties += t * t * t - t;
    i = j;
  }
  const double m = static_cast<double>(x.size()), n = static_cast<double>(y.size()), big = m + n;
  const double var = m * n / 12 * (big + 1 - ties / (big * (big - 1)));
  const double z = std::max(std::fabs(w - m * (big + 1) / 2) - 0.5, 0.0) / std::sqrt(var);
  return std::min(1.0, std::erfc(z / std::sqrt(2.0)));
}

std::vector<double> WindowValues(const Trial& t, size_t direction, bool short_term) {
  std::vector<double> v;
  if (!t.stability.lyapunov[direction].result) return v;
  for (const auto& w : t.stability.lyapunov[direction].result->windows) {
    v.push_back(short_term ? w.lambda_s : w.lambda_l);
  }
  return v;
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

// λ carries the paper's asterisk too: rank-sum of the trial's windows
// against the baseline's.
TEST(Compare, LambdaPValuesAgainstTheBaselineWindows) {
  constexpr double kPTolerance = 1e-6;  // issue 6: to 1e-6 of the textbook formula
  const Trial tc1 = MakeTrial("S1", "TC", 7.0, 24.0, 1);
  const Trial tc2 = MakeTrial("S2", "TC", 8.0, 33.0, 2);
  const Trial ac1 = MakeTrial("S1", "AC 15 Nm/deg", 6.5, 30.0, 3);  // λ_S clearly lower
  Trial ac2 = MakeTrial("S2", "AC 15 Nm/deg", 8.01, 33.0, 4);       // λ_S about the same
  ac2.stability.lyapunov[1].result.reset();                          // AP failed
  ac2.stability.lyapunov[1].error = "AMI: the series is constant";
  const nlohmann::json c = CompareTrials({ac1, ac2}, {tc1, tc2});
  const double alpha = c["alpha"].get<double>();
  for (size_t row = 2; row < 4; ++row) {
    const Trial& t = row == 2 ? ac1 : ac2;
    const Trial& b = row == 2 ? tc1 : tc2;
    for (size_t d = 0; d < 3; ++d) {
      const nlohmann::json& l = c["trials"][row]["lyapunov"][kDirectionNames[d]];
      if (!t.stability.lyapunov[d].result) {
        EXPECT_TRUE(l.contains("error")) << l.dump();
        continue;
      }
      for (const bool s : {true, false}) {
        const double p = TextbookRankSumP(WindowValues(t, d, s), WindowValues(b, d, s));
        const nlohmann::json& jp = l[s ? "p_s" : "p_l"];
        ASSERT_TRUE(jp.is_number()) << l.dump();
        EXPECT_NEAR(jp.get<double>(), p, kPTolerance) << row << " " << d << " " << s;
        EXPECT_EQ(l[s ? "significant_s" : "significant_l"].get<bool>(), p < alpha);
      }
    }
  }
  // 6.5 vs 7.0 ± 0.05 over 25 windows each: far apart.
  EXPECT_TRUE(c["trials"][2]["lyapunov"]["ml"]["significant_s"].get<bool>());
  // The baseline's own row has no p.
  EXPECT_TRUE(c["trials"][0]["lyapunov"]["ml"]["p_s"].is_null());
  EXPECT_FALSE(c["trials"][0]["lyapunov"]["ml"]["significant_s"].get<bool>());
  // An empty baseline side: null p, not significant.
  Trial tc_empty = tc1;
  tc_empty.stability.lyapunov[2].result.reset();
  tc_empty.stability.lyapunov[2].error = "too few strides";
  const nlohmann::json e = CompareTrials({ac1}, {tc_empty});
  EXPECT_TRUE(e["trials"][1]["lyapunov"]["vt"]["p_l"].is_null());
  EXPECT_FALSE(e["trials"][1]["lyapunov"]["vt"]["significant_l"].get<bool>());
  // The pooled average against the pooled baselines.
  std::vector<double> pooled_ac = WindowValues(ac1, 0, true), pooled_tc = WindowValues(tc1, 0, true);
  for (double v : WindowValues(ac2, 0, true)) pooled_ac.push_back(v);
  for (double v : WindowValues(tc2, 0, true)) pooled_tc.push_back(v);
  EXPECT_NEAR(c["averages"][1]["lyapunov"]["ml"]["p_s"].get<double>(),
              TextbookRankSumP(pooled_ac, pooled_tc), kPTolerance);

  // CSV columns and the Markdown asterisk on λ.
  const std::string csv = CompareCsv(c);
  const std::string header = csv.substr(0, csv.find('\n'));
  for (const char* col : {"ml_p_s", "ml_p_l", "ml_significant_s", "vt_significant_l"}) {
    EXPECT_NE(header.find(std::string(",") + col + ","), std::string::npos) << col;
  }
  const std::string md = CompareMarkdown(c);
  const size_t ls = md.find(": λ_S"), ll = md.find(": λ_L");
  ASSERT_NE(ls, std::string::npos);
  const std::string ls_table = md.substr(ls, ll - ls);
  const size_t ac_row = ls_table.find("| AC 15 Nm/deg |");
  ASSERT_NE(ac_row, std::string::npos);
  const std::string ac_line = ls_table.substr(ac_row, ls_table.find('\n', ac_row) - ac_row);
  EXPECT_NE(ac_line.find("(*)"), std::string::npos) << ac_line;
  const size_t tc_row = ls_table.find("| TC |");
  const std::string tc_line = ls_table.substr(tc_row, ls_table.find('\n', tc_row) - tc_row);
  EXPECT_EQ(tc_line.find("(*)"), std::string::npos) << tc_line;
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
