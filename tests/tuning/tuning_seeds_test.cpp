// The tuning seeds come from a key (tuning_seeds.h), never a fixed list:
// the draw follows SplitMix64 (checked against the generator's published
// output for seed 1234567), stays inside the tuning range, never meets a
// fresh seed, and a job's [search] seed_key reaches the search and
// result.json.
#include "tuning/tuning_seeds.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <set>
#include <string>

#include "datasets/input_error.h"
#include "tuning/fresh_seed_stats.h"
#include "tuning/tune_job.h"

namespace ankletune::tuning {
namespace {
namespace fs = std::filesystem;

// SplitMix64 from state 1234567 (Vigna's splitmix64.c; the sequence every
// port is checked against): 6457827717110365317, 3203168211198807973,
// 9817491932198370423.
TEST(TuningSeedsTest, FollowSplitMix64FromTheKey) {
  const uint64_t key = 1234567ull ^ 0x7475ull;  // the draw's salt
  const std::vector<uint64_t> s = DrawTuningSeeds(key, 3);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0], 1000u + 6457827717110365317ull % (1ull << 20));
  EXPECT_EQ(s[1], 1000u + 3203168211198807973ull % (1ull << 20));
  EXPECT_EQ(s[2], 1000u + 9817491932198370423ull % (1ull << 20));
}

TEST(TuningSeedsTest, ContinueTheListAndNeverMeetAFreshSeed) {
  for (uint64_t key : {0ull, 23ull, 0xdeadbeefull}) {
    const std::vector<uint64_t> all = DrawTuningSeeds(key, 200);
    EXPECT_EQ(std::set<uint64_t>(all.begin(), all.end()).size(), 200u) << "repeats, key " << key;
    const std::vector<uint64_t> tail = DrawTuningSeeds(key, 50, 150);
    EXPECT_TRUE(std::equal(tail.begin(), tail.end(), all.begin() + 150)) << key;
    const std::vector<uint64_t> fresh = DrawFreshSeeds(key, 200);
    for (uint64_t s : all) {
      EXPECT_GE(s, 1000u);
      EXPECT_LT(s, 1000u + (1ull << 20));
      EXPECT_EQ(std::count(fresh.begin(), fresh.end(), s), 0) << s;
    }
  }
  EXPECT_NE(DrawTuningSeeds(1, 3), DrawTuningSeeds(2, 3));
}

constexpr const char* kJob = R"(
source = "synthetic"
evaluations = 8
seeds_per_evaluation = 2
fresh_seeds = 2
terrains = ["63"]
[variables.K_d_nm_per_deg]
lower = 5
upper = 25
start = 15
[variables.K]
lower = 0.1
upper = 0.9
start = 0.45
[synthetic]
optimum = [12.5, 0.3]
noise_sd = 0.01
)";

nlohmann::json RunJob(const std::string& text, const std::string& dir) {
  const fs::path out = fs::temp_directory_path() / dir;
  fs::remove_all(out);
  TuneRunOptions opt;
  opt.out_dir = out;
  opt.threads = 1;
  return RunTuneJob(ParseTuneJob(text, "job.toml"), opt);
}

TEST(TuneJobSeedsTest, SeedKeyDrawsTheTuningSeedsAndIsRecorded) {
  const nlohmann::json keyed = RunJob(std::string(kJob) + "[search]\nseed_key = 77\n", "ankletune_seedkey_a");
  EXPECT_EQ(keyed["seed_key"].get<uint64_t>(), 77u);
  EXPECT_EQ(keyed["runs"][0]["tuning_seeds"].get<std::vector<uint64_t>>(), DrawTuningSeeds(77, 2));
  // Without the key the tuning seeds follow the fresh seeds' key (the job
  // file's hash), so another job text draws other seeds.
  const nlohmann::json plain = RunJob(kJob, "ankletune_seedkey_b");
  const uint64_t hash = std::stoull(plain["job_sha"].get<std::string>(), nullptr, 16);
  EXPECT_EQ(plain["seed_key"].get<uint64_t>(), hash);
  EXPECT_EQ(plain["runs"][0]["tuning_seeds"].get<std::vector<uint64_t>>(), DrawTuningSeeds(hash, 2));
  EXPECT_NE(plain["runs"][0]["tuning_seeds"], keyed["runs"][0]["tuning_seeds"]);
}

TEST(TuneJobSeedsTest, BadSeedKeyIsRefusedNamingTheKey) {
  for (const char* bad : {"seed_key = -3\n", "seed_key = \"a\"\n", "seed_key = 1.5\n"}) {
    std::string error;
    try {
      ParseTuneJob(std::string(kJob) + "[search]\n" + bad, "job.toml");
    } catch (const datasets::InputError& e) {
      error = e.what();
    }
    EXPECT_NE(error.find("search.seed_key"), std::string::npos) << bad << ": " << error;
    EXPECT_NE(error.find(">= 0"), std::string::npos) << bad << ": " << error;
  }
}

}  // namespace
}  // namespace ankletune::tuning
