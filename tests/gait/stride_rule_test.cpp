// One stride rule for analyze, compare and tune (gait/stride_rule.h): the
// same session analysed as `analyze` does (AnalyzeSession) and as `compare`
// does (AnalyseTrial → CompareTrials) drops the same strides and states the
// same rule; the rule's numbers against min(25, n − 175) worked by hand.
#include "gait/stride_rule.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "datasets/input_error.h"
#include "datasets/synth/session_generator.h"
#include "gait/analysis.h"
#include "gait/compare.h"

namespace ankletune::gait {
namespace {

TEST(StrideRule, TheSharedRuleDropsWhatLeaves175) {
  const StrideOptions rule = AnalysisOptions{}.strides;
  // By hand: min(25, n - 175), none at or below 175.
  EXPECT_EQ(DropFirstFor(200, rule), 25u);
  EXPECT_EQ(DropFirstFor(199, rule), 24u);  // the demo session: 24, not 25
  EXPECT_EQ(DropFirstFor(190, rule), 15u);
  EXPECT_EQ(DropFirstFor(175, rule), 0u);
  EXPECT_EQ(DropFirstFor(60, rule), 0u);
  EXPECT_EQ(rule.keep, 175u);
  const nlohmann::json j = StrideRuleJson(rule);
  EXPECT_TRUE(j["drop_first_auto"].get<bool>());
  EXPECT_EQ(j["text"], StrideRuleText(rule));
}

TEST(StrideRule, ParsesTheCommandLineForm) {
  EXPECT_TRUE(ParseStrideRule("auto", 175).drop_first_auto);
  const StrideOptions fixed = ParseStrideRule("7", 100);
  EXPECT_FALSE(fixed.drop_first_auto);
  EXPECT_EQ(fixed.drop_first, 7u);
  EXPECT_EQ(fixed.keep, 100u);
  for (const char* bad : {"-1", "x", "3x", ""}) {
    try {
      ParseStrideRule(bad, 175, "--drop-first");
      ADD_FAILURE() << bad;
    } catch (const datasets::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--drop-first: '" + std::string(bad) + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(StrideRule, AnalyzeAndCompareDropTheSameStridesAndSayHow) {
  datasets::synth::SessionGeneratorOptions o;
  o.strides = 190;
  o.seed = 21;
  const datasets::Session s = datasets::synth::GenerateSession(o).session;
  AnalysisOptions ao;
  ao.stability = false;
  const nlohmann::json analysis = AnalyzeSession(s, ao);
  const auto& summary = analysis["strides"]["summary"]["left"];
  const size_t detected = summary["detected"].get<size_t>();
  ASSERT_GT(detected, 175u);
  const size_t by_hand = std::min<size_t>(25, detected - 175);
  EXPECT_EQ(summary["dropped_first"].get<size_t>(), by_hand);

  StabilityOptions so;
  so.compute_lyapunov = false;
  const Trial t = AnalyseTrial(s, "s190", "0", AnalysisOptions{}, so);
  EXPECT_EQ(t.strides.total, detected);
  EXPECT_EQ(t.strides.dropped_first, by_hand);
  EXPECT_EQ(t.strides.kept, summary["kept"].get<size_t>());
  const nlohmann::json c = CompareTrials({}, {t});
  EXPECT_EQ(c["stride_rule"]["text"], analysis["strides"]["rule"]["text"]);
  EXPECT_EQ(c["trials"][0]["strides"]["dropped_first"].get<size_t>(), by_hand);
  EXPECT_NE(CompareMarkdown(c).find("Strides: " + analysis["strides"]["rule"]["text"].get<std::string>()),
            std::string::npos);
  EXPECT_NE(CompareCsv(c).find(",strides_detected,strides_dropped_first,strides_kept,stride_rule"), std::string::npos);
}

TEST(StrideRule, CompareRefusesTrialsAnalysedWithDifferentRules) {
  datasets::synth::SessionGeneratorOptions o;
  o.strides = 40;
  const datasets::Session s = datasets::synth::GenerateSession(o).session;
  StabilityOptions so;
  so.compute_lyapunov = false;
  AnalysisOptions other;
  other.strides = ParseStrideRule("3", 175);
  const Trial base = AnalyseTrial(s, "base", "0", AnalysisOptions{}, so);
  const Trial odd = AnalyseTrial(s, "odd", "0", other, so);
  EXPECT_THROW(CompareTrials({odd}, {base}), datasets::InputError);
}

}  // namespace
}  // namespace ankletune::gait
