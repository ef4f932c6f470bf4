// `ankletune compare --embedding per-subject` through the built binary: two
// subjects (synthetic sessions, TC baseline and AC10 / AC20 each). The test
// analyses every session on its own with `ankletune analyze`, takes each
// trial's own delay and dimension per direction from analysis.json and
// computes the subject's choice itself (the upper median over the subject's
// trials, baselines included). comparison.json must record that choice, and
// every trial of a subject must use it in every direction. Where a trial's
// own delay is the subject's, its λ_S under the fixed embedding must equal
// what `ankletune analyze` gives at that delay and dimension (its λ at
// d-1, d, d+1); where it is not, λ_S must differ from the trial's own.
// Skips when the binary has not been built.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/ankletune_cli.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

const fs::path kBinary = ankletune::test::AnkletuneBinary();
const char* const kDirections[] = {"ml", "ap", "vt"};

using Result = ankletune::test::CliResult;
using ankletune::test::RunAnkletune;

json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

struct Own {
  int delay = 0, dim = 0;
  double lambda_s = 0.0;
  json sensitivity;
};

TEST(CompareEmbedding, PerSubjectFixesTheMedianDelayAndDimensionForEveryTrialOfTheSubject) {
  if (!fs::exists(kBinary)) GTEST_SKIP() << kBinary << " not built";
  const fs::path work = fs::path(ANKLETUNE_BINARY_DIR) / "tests" / "e2e" / "compare_embedding_work";
  fs::remove_all(work);
  fs::create_directories(work);

  const std::map<std::string, int> seeds = {{"S1", 3}, {"S2", 11}};
  const std::vector<std::string> trials = {"tc_63", "ac10_63", "ac20_63"};
  std::map<std::string, std::map<std::string, std::array<Own, 3>>> own;  // subject → trial → dir
  std::string sessions, baselines;
  for (const auto& [subject, seed] : seeds) {
    const fs::path job = work / (subject + ".toml");
    std::ofstream(job) << "[generate]\nsource = \"synthetic\"\nseed = " << seed
                       << "\nstrides = 200\nsubject_id = \"" << subject
                       << "\"\nterrains_kn_per_m = [63.0]\nk_d_nm_per_deg = [10.0, 20.0]\n";
    const Result gen = RunAnkletune("run '" + job.string() + "' --out '" + (work / subject).string() + "'");
    ASSERT_EQ(gen.exit_code, 0) << gen.output;
    for (const std::string& t : trials) {
      const fs::path session = work / subject / "generate" / t;
      (t.rfind("tc", 0) == 0 ? baselines : sessions) +=
          (t.rfind("tc", 0) == 0 ? " --baseline '" : " '") + session.string() + "'";
      const fs::path an = work / ("analysis_" + subject + "_" + t);
      const Result r = RunAnkletune("analyze '" + session.string() + "' --out '" + an.string() + "'");
      ASSERT_EQ(r.exit_code, 0) << r.output;
      const json a = ReadJson(an / "analysis.json");
      for (int d = 0; d < 3; ++d) {
        const json& l = a.at("lyapunov").at(kDirections[d]);
        Own& o = own[subject][t][d];
        o.delay = l.at("windows").at(0).at("delay").get<int>();
        o.dim = l.at("windows").at(0).at("dim").get<int>();
        o.lambda_s = l.at("lambda_s").at("mean").get<double>();
        o.sensitivity = l.at("dimension_sensitivity");
      }
    }
  }

  const fs::path out = work / "comparison";
  const Result cmp = RunAnkletune("compare" + sessions + baselines + " --embedding per-subject --out '" +
                         out.string() + "'");
  ASSERT_EQ(cmp.exit_code, 0) << cmp.output;
  const json c = ReadJson(out / "comparison.json");
  ASSERT_EQ(c.at("embedding").at("choice"), "per_subject");
  EXPECT_FALSE(c.at("embedding").at("note").get<std::string>().empty());

  int fixed_differs = 0, cross_checked = 0;
  for (const auto& [subject, by_trial] : own) {
    SCOPED_TRACE(subject);
    const json& rec = c.at("embedding").at("subjects").at(subject);
    EXPECT_EQ(rec.at("from_sessions").size(), trials.size());
    for (int d = 0; d < 3; ++d) {
      SCOPED_TRACE(kDirections[d]);
      // The upper median of the subject's own choices, computed here.
      std::vector<int> delays, dims;
      for (const auto& [t, o] : by_trial) {
        delays.push_back(o[d].delay);
        dims.push_back(o[d].dim);
      }
      std::sort(delays.begin(), delays.end());
      std::sort(dims.begin(), dims.end());
      const int delay = delays[delays.size() / 2], dim = dims[dims.size() / 2];
      EXPECT_EQ(rec.at(kDirections[d]).at("delay").get<int>(), delay);
      EXPECT_EQ(rec.at(kDirections[d]).at("dim").get<int>(), dim);

      // Every trial of the subject, baseline included, under that one choice.
      int seen = 0;
      for (const json& trial : c.at("trials")) {
        if (trial.at("subject") != subject) continue;
        ++seen;
        const json& l = trial.at("lyapunov").at(kDirections[d]);
        EXPECT_EQ(l.at("delay").get<int>(), delay) << trial.at("session");
        EXPECT_EQ(l.at("dim").get<int>(), dim) << trial.at("session");
        const std::string name = fs::path(trial.at("session").get<std::string>()).filename();
        const Own& o = by_trial.at(name)[d];
        const double lambda_s = l.at("lambda_s").at("mean").get<double>();
        if (o.delay == delay) {
          // Same delay: analyze's λ at that dimension (d-1, d or d+1 of its own).
          const json& dims_json = o.sensitivity.at("dims");
          for (size_t k = 0; k < dims_json.size(); ++k) {
            if (dims_json[k].get<int>() != dim) continue;
            EXPECT_NEAR(lambda_s, o.sensitivity.at("lambda_s").at(k).get<double>(),
                        1e-9 * std::abs(lambda_s)) << name;
            ++cross_checked;
          }
        } else {
          EXPECT_GT(std::abs(lambda_s - o.lambda_s), 1e-6) << name << ": the fixed embedding changed nothing";
          ++fixed_differs;
        }
      }
      EXPECT_EQ(seen, static_cast<int>(trials.size()));
    }
  }
  // The sessions are such that both cases occur, so neither branch is vacuous.
  EXPECT_GT(fixed_differs, 0);
  EXPECT_GT(cross_checked, 0);

  // The default records each trial's own choice (what analyze found).
  const Result per_trial = RunAnkletune("compare" + sessions + baselines + " --out '" + (work / "per_trial").string() + "'");
  ASSERT_EQ(per_trial.exit_code, 0) << per_trial.output;
  const json p = ReadJson(work / "per_trial" / "comparison.json");
  EXPECT_EQ(p.at("embedding").at("choice"), "per_trial");
  EXPECT_FALSE(p.at("embedding").contains("subjects"));
  for (const json& trial : p.at("trials")) {
    const std::string name = fs::path(trial.at("session").get<std::string>()).filename();
    const Own* o = own.at(trial.at("subject").get<std::string>()).at(name).data();
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(trial.at("lyapunov").at(kDirections[d]).at("delay").get<int>(), o[d].delay) << name;
      EXPECT_EQ(trial.at("lyapunov").at(kDirections[d]).at("dim").get<int>(), o[d].dim) << name;
    }
  }
}

}  // namespace
