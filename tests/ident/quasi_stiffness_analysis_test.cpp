// End to end on generated sessions with a known ankle moment-angle relation:
// AnalyzeSession + the ident estimator recover the quasi-stiffness within
// 5 %, report the AC tracking error, and report stride reductions.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "datasets/input_error.h"
#include "datasets/synth/session_generator.h"
#include "datasets/units.h"
#include "gait/analysis.h"
#include "ident/quasi_stiffness.h"

namespace ankletune::ident {
namespace {

constexpr double kStiffnessTolerance = 0.05;  // relative, the acceptance figure

gait::AnalysisOptions Options() {
  gait::AnalysisOptions o;
  QuasiStiffnessOptions q;
  q.bootstrap_samples = 100;
  o.quasi_stiffness = MakeQuasiStiffnessEstimator(q);
  o.stability = false;  // not under test here, and the costliest part
  return o;
}

void ExpectStiffness(const nlohmann::json& qs, double k_nm_per_deg) {
  ASSERT_TRUE(qs["computed"].get<bool>()) << qs.dump();
  EXPECT_NEAR(qs["at_60pct_stance_nm_per_deg"].get<double>(), k_nm_per_deg,
              kStiffnessTolerance * k_nm_per_deg);
  EXPECT_NEAR(qs["mean_20_85_nm_per_deg"].get<double>(), k_nm_per_deg,
              kStiffnessTolerance * k_nm_per_deg);
  // Per bin away from the window's ends: the paper's 2nd-order 5 Hz filter
  // smears the swing/foot-strike moment (where M != K (q - q_ref)) into the
  // loading-response plateau of the angle, biasing the first bins (the
  // reason the paper reports 20-85 % only). The generator's relation itself
  // is exact; with a 20 Hz filter every bin matches (next test).
  for (const auto& bin : qs["curve"]) {
    const int pct = bin["stance_pct"].get<int>();
    if (pct < 30 || pct > 80) continue;
    EXPECT_NEAR(bin["value"].get<double>(), k_nm_per_deg, kStiffnessTolerance * k_nm_per_deg)
        << "stance " << pct;
  }
}

TEST(QuasiStiffnessAnalysis, TibiaControllerSessionRecoversFiveNmPerDeg) {
  datasets::synth::SessionGeneratorOptions g;
  g.strides = 200;
  g.seed = 21;
  const auto gen = datasets::synth::GenerateSession(g);
  const nlohmann::json an = gait::AnalyzeSession(gen.session, Options());
  EXPECT_EQ(an["events"]["method"], "forcemat");
  EXPECT_EQ(an["strides"]["summary"]["left"]["kept"].get<size_t>(), 175u);
  EXPECT_EQ(an["strides"]["summary"]["left"]["reduction"], "");
  ExpectStiffness(an["quasi_stiffness"],
                  datasets::units::NmPerRadToNmPerDeg(gen.truth.quasi_stiffness_nm_per_rad));
  EXPECT_TRUE(an["quasi_stiffness"]["tracking"].is_null());
}

TEST(QuasiStiffnessAnalysis, EveryBinMatchesWithAWiderFilter) {
  datasets::synth::SessionGeneratorOptions g;
  g.strides = 60;
  g.seed = 2;
  g.angle_noise_rad = 0.0;  // less filtering would let noise through at the
  g.moment_noise_nm = 0.0;  // angle's plateau near 85 %
  const auto gen = datasets::synth::GenerateSession(g);
  gait::AnalysisOptions o = Options();
  o.strides.drop_first = 5;
  o.strides.drop_first_auto = false;  // exactly 5, whatever the count
  o.pipeline.prosthesis.cutoff_hz = 20.0;
  const nlohmann::json an = gait::AnalyzeSession(gen.session, o);
  const double truth = datasets::units::NmPerRadToNmPerDeg(gen.truth.quasi_stiffness_nm_per_rad);
  for (const auto& bin : an["quasi_stiffness"]["curve"]) {
    EXPECT_NEAR(bin["value"].get<double>(), truth, kStiffnessTolerance * truth)
        << "stance " << bin["stance_pct"];
  }
}

TEST(QuasiStiffnessAnalysis, AdmittanceSessionReportsTrackingAgainstKd) {
  datasets::synth::SessionGeneratorOptions g;
  g.strides = 80;
  g.seed = 4;
  g.controller = datasets::ControllerKind::kAdmittance;
  g.quasi_stiffness_nm_per_rad = datasets::units::NmPerDegToNmPerRad(14.0);
  g.k_d_nm_per_rad = datasets::units::NmPerDegToNmPerRad(15.0);
  g.moment_reference_angle_rad = datasets::units::DegToRad(-13.0);
  g.stiffness_cv = 0.03;
  const auto gen = datasets::synth::GenerateSession(g);
  gait::AnalysisOptions o = Options();
  o.events = gait::EventMethod::kMarkers;
  const nlohmann::json an = gait::AnalyzeSession(gen.session, o);
  const double truth = datasets::units::NmPerRadToNmPerDeg(gen.truth.quasi_stiffness_nm_per_rad);
  ExpectStiffness(an["quasi_stiffness"], truth);
  EXPECT_NEAR(an["quasi_stiffness"]["k_d_nm_per_deg"].get<double>(), 15.0, 1e-9);
  EXPECT_NEAR(an["quasi_stiffness"]["tracking"]["error_at_60pct_nm_per_deg"].get<double>(),
              truth - 15.0, kStiffnessTolerance * truth);
  // The shared stride rule drops min(25, 80 - 175) → none of 80; 80 < 175
  // kept: an explicit reduction, not silence.
  const std::string reduction = an["strides"]["summary"]["left"]["reduction"];
  EXPECT_EQ(reduction.rfind("80 strides kept, 175 asked", 0), 0u) << reduction;
  bool warned = false;
  for (const auto& w : an["warnings"]) warned |= w.get<std::string>().find("175 asked") != std::string::npos;
  EXPECT_TRUE(warned);
}

TEST(QuasiStiffnessAnalysis, ProsthesisEventsAgreeWithForceMat) {
  datasets::synth::SessionGeneratorOptions g;
  g.strides = 60;
  g.seed = 8;
  g.record_events = true;
  const auto gen = datasets::synth::GenerateSession(g);
  gait::AnalysisOptions o = Options();
  o.events = gait::EventMethod::kProsthesisLog;
  o.strides.drop_first = 5;
  o.strides.drop_first_auto = false;  // exactly 5, whatever the count
  const nlohmann::json an = gait::AnalyzeSession(gen.session, o);
  ExpectStiffness(an["quasi_stiffness"],
                  datasets::units::NmPerRadToNmPerDeg(gen.truth.quasi_stiffness_nm_per_rad));
  bool compared = false, recorded = false;
  for (const auto& row : an["event_agreement"]) {
    if (row["other"] == "recorded" && row["side"] == "left") {
      recorded = true;
      EXPECT_LE(row["median_abs_diff_ms"].get<double>(), 10.0) << row.dump();
      EXPECT_GE(row["matched"].get<size_t>() + 1, row["n_reference"].get<size_t>());
    }
    if (row["other"] == "forcemat" && row["side"] == "left") {
      compared = true;
      EXPECT_LE(row["median_abs_diff_ms"].get<double>(), 10.0) << row.dump();
    }
  }
  EXPECT_TRUE(compared);
  EXPECT_TRUE(recorded);
}

}  // namespace
}  // namespace ankletune::ident
