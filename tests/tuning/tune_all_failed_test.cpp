// A tune job whose evaluations all failed (issue 20): every rollout gives a
// non-finite metric, so every cost "is not finite"; the run's "optimum" is
// only the start point, and no parameter file may be exported from it.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>

#include <nlohmann/json.hpp>

#include "tuning/tune_job.h"

namespace ankletune::tuning {
namespace {

namespace fs = std::filesystem;

constexpr const char* kJob = R"(
source = "simulated"
evaluations = 6
seeds_per_evaluation = 1
fresh_seeds = 1
terrains = ["63"]
[variables.K_d_nm_per_deg]
lower = 5
upper = 30
start = 15
)";

TEST(TuneAllFailed, EveryEvaluationFailedIsAnErrorNamingTheFirstReason) {
  const TuneJob job = ParseTuneJob(kJob, "job.toml");
  const fs::path out = fs::temp_directory_path() / ("tune_all_failed_" + std::to_string(::getpid()));
  fs::remove_all(out);
  TuneRunOptions opt;
  opt.out_dir = out;
  opt.rollout = [](const ControllerSetting&, const std::string&, uint64_t) {
    GaitMetrics m;
    for (const char* d : {"ml", "ap", "vt"}) {
      m[std::string("lambda_s_") + d] = std::numeric_limits<double>::quiet_NaN();
      m[std::string("lambda_l_") + d] = std::numeric_limits<double>::quiet_NaN();
    }
    m["mos_ml_left_mm"] = m["mos_ml_right_mm"] = 20.0;
    m["mos_ap_left_mm"] = m["mos_ap_right_mm"] = 30.0;  // every weighted metric present
    m["fell"] = 0.0;
    return m;
  };
  const nlohmann::json r = RunTuneJob(job, opt);
  fs::remove_all(out);
  ASSERT_FALSE(r["runs"][0]["history"].empty());
  for (const auto& e : r["runs"][0]["history"]) ASSERT_FALSE(e["ok"].get<bool>()) << e.dump();
  try {
    ThrowIfEveryEvaluationFailed(r);
    FAIL() << "a job with no successful evaluation was accepted";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no parameter file written"), std::string::npos) << what;
    EXPECT_NE(what.find("evaluations failed"), std::string::npos) << what;
  }
  // One success is enough to keep the run.
  nlohmann::json one_ok = r;
  one_ok["runs"][0]["history"][0]["ok"] = true;
  EXPECT_NO_THROW(ThrowIfEveryEvaluationFailed(one_ok));
}

}  // namespace
}  // namespace ankletune::tuning
