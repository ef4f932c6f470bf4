#include "tuning/fresh_seed_stats.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "tuning/tune_job.h"

namespace ankletune::tuning {
namespace {

const std::vector<double> kTuned = {2.91, 2.85, 3.02, 2.77, 2.95, 2.88};
const std::vector<double> kRef = {2.97, 2.93, 2.99, 2.86, 3.01, 2.95};

// Reference values from SciPy 1.10.1 (Debian python3-scipy):
//   /usr/bin/python3 -c "from scipy import stats; import numpy as np;
//     a=np.array([2.91,2.85,3.02,2.77,2.95,2.88]); b=np.array([2.97,2.93,2.99,2.86,3.01,2.95]);
//     r=stats.ttest_rel(a,b); d=a-b; print(r.statistic, r.pvalue, d.mean(),
//     d.std(ddof=1)/np.sqrt(len(d)))"
//   -3.115426512203621 0.026388309922945143 -0.055000000000000014 0.017654083569153784
TEST(FreshSeedStatsTest, PairedTTestMatchesScipy) {
  const PairedDifference d = PairedTTest(kTuned, kRef);
  EXPECT_NEAR(d.mean, -0.055000000000000014, 1e-14);
  EXPECT_NEAR(d.se, 0.017654083569153784, 1e-14);
  EXPECT_NEAR(d.t, -3.115426512203621, 1e-11);
  EXPECT_NEAR(d.p, 0.026388309922945143, 1e-11);
  EXPECT_EQ(d.n, 6);
  // Symmetric: the p-value of the swapped pair is the same.
  EXPECT_NEAR(PairedTTest(kRef, kTuned).p, d.p, 1e-15);
}

TEST(FreshSeedStatsTest, MeanAndStandardErrorClosedForm) {
  // {1, 2, 3, 4}: mean 2.5, s² = 5/3, SE = √(5/3/4).
  const MeanSe m = MeanAndStandardError({1, 2, 3, 4});
  EXPECT_DOUBLE_EQ(m.mean, 2.5);
  EXPECT_NEAR(m.se, std::sqrt(5.0 / 3.0 / 4.0), 1e-15);
  EXPECT_TRUE(std::isnan(MeanAndStandardError({1.0}).se));
  EXPECT_THROW(MeanAndStandardError({}), std::invalid_argument);
  EXPECT_THROW(PairedTTest({1, 2}, {1}), std::invalid_argument);
}

TEST(FreshSeedStatsTest, SentenceSaysByHowMuchAndHowSure) {
  PairedDifference d;
  d.mean = -0.05;
  d.se = 0.025;
  d.p = 0.1;
  d.n = 6;
  EXPECT_EQ(DescribeDifference("AC20", d), "beats AC20 by 0.050 ± 0.025 (p = 0.10, 6 seeds)");
  d.mean = 0.2;
  d.p = 0.0004;
  EXPECT_EQ(DescribeDifference("TC", d), "loses to TC by 0.200 ± 0.025 (p = 4.0e-04, 6 seeds)");
}

TEST(FreshSeedStatsTest, FreshSeedsComeFromTheJobKeyNotAFixedList) {
  const std::vector<uint64_t> a = DrawFreshSeeds(1, 64), b = DrawFreshSeeds(2, 64);
  EXPECT_EQ(a, DrawFreshSeeds(1, 64));
  EXPECT_EQ(std::vector<uint64_t>(a.begin(), a.begin() + 16), DrawFreshSeeds(1, 16));
  EXPECT_EQ(std::set<uint64_t>(a.begin(), a.end()).size(), 64u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NE(a[i], b[i]);
    EXPECT_FALSE(a[i] >= 1000 && a[i] < 1000 + (1u << 20)) << "inside the tuning seeds' range";
  }
  // The default key is the job file's hash: two jobs differing in one
  // comment draw different seeds; a given fresh_seed_key overrides it.
  const std::string job = "source = \"synthetic\"\n[variables.K]\nlower = 0.1\nupper = 0.9\n"
                          "[synthetic]\noptimum = [0.3]\n";
  const TuneJob j1 = ParseTuneJob(job, "a.toml"), j2 = ParseTuneJob(job + "# x\n", "b.toml");
  EXPECT_NE(j1.job_hash, j2.job_hash);
  EXPECT_FALSE(j1.fresh_seed_key_given);
  const TuneJob k = ParseTuneJob("fresh_seed_key = 42\n" + job, "c.toml");
  EXPECT_TRUE(k.fresh_seed_key_given);
  EXPECT_EQ(k.fresh_seed_key, 42u);
  EXPECT_THROW(ParseTuneJob("fresh_seed_key = -1\n" + job, "d.toml"), std::exception);
  EXPECT_THROW(ParseTuneJob(job + "[search]\nparallel_candidates = 0\n", "e.toml"), std::exception);
}


// Fresh seeds scale with the workers: 3 on one machine's 2, at least 16 on
// a cluster, enough to fill it once; a job's fresh_seeds overrides.
TEST(FreshSeedStatsTest, FreshSeedCountScalesWithTheWorkers) {
  const std::string job = "source = \"synthetic\"\n[variables.K]\nlower = 0.1\nupper = 0.9\n"
                          "[synthetic]\noptimum = [0.3]\n";
  const TuneJob d = ParseTuneJob(job, "a.toml");
  EXPECT_FALSE(d.fresh_seeds_given);
  EXPECT_EQ(FreshSeedCountFor(d, 1, 10).count, 3);
  EXPECT_EQ(FreshSeedCountFor(d, 2, 10).count, 3);
  EXPECT_EQ(FreshSeedCountFor(d, 1, 10).rule, FreshSeedCountFor(d, 2, 10).rule);
  EXPECT_EQ(FreshSeedCountFor(d, 3, 10).count, 16);
  EXPECT_EQ(FreshSeedCountFor(d, 64, 10).count, 16);
  EXPECT_EQ(FreshSeedCountFor(d, 161, 10).count, 17);   // ceil(161 / 10)
  EXPECT_EQ(FreshSeedCountFor(d, 256, 10).count, 26);
  EXPECT_EQ(FreshSeedCountFor(d, 256, 2).count, 128);
  const TuneJob given = ParseTuneJob("fresh_seeds = 5\n" + job, "b.toml");
  EXPECT_EQ(FreshSeedCountFor(given, 256, 10).count, 5);
  EXPECT_EQ(FreshSeedCountFor(given, 256, 10).rule, "job key fresh_seeds");
  for (const char* bad : {"fresh_seeds = 0\n", "fresh_seeds = 10001\n"}) {
    try {
      ParseTuneJob(bad + job, "c.toml");
      ADD_FAILURE() << bad;
    } catch (const std::exception& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("c.toml: fresh_seeds: must be in [1, 10000]"), std::string::npos) << m;
    }
  }
}

// A synthetic job on 4 threads re-measures on 16 fresh seeds, recorded.
TEST(FreshSeedStatsTest, AJobOnFourWorkersUsesSixteenFreshSeeds) {
  const TuneJob job = ParseTuneJob(
      "source = \"synthetic\"\nevaluations = 6\n[variables.K]\nlower = 0.1\nupper = 0.9\n"
      "[synthetic]\noptimum = [0.3]\nnoise_sd = 0.01\n", "j.toml");
  const auto out = std::filesystem::temp_directory_path() /
                   ("ankletune_fresh_count_" + std::to_string(::getpid()));
  std::filesystem::remove_all(out);
  TuneRunOptions opt;
  opt.out_dir = out;
  opt.threads = 4;
  const nlohmann::json r = RunTuneJob(job, opt);
  EXPECT_EQ(r["fresh_seed_count"]["count"], 16);
  EXPECT_EQ(r["runs"][0]["fresh_seeds"].size(), 16u);
  EXPECT_EQ(r["runs"][0]["fresh_seed_statistics"]["synthetic"]["tuned_minus"]["start"]["n"], 16);
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace ankletune::tuning
