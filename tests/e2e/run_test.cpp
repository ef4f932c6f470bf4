// `ankletune run` end to end on a reduced demo job (one terrain, TC and AC
// at K_d = 10 and 20, a short logged tuning): every stage's outputs exist
// and agree with each other, a re-run is fully cached, changing the export
// settings re-runs only export and push, and a failing stage stops the job
// keeping what completed. Runs the built binary (issue 12).
#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "controllers/parameter_block.h"
#include "datasets/atomic_file.h"
#include "tests/e2e/ankletune_cli.h"

namespace {

namespace controllers = ankletune::controllers;
namespace datasets = ankletune::datasets;

namespace fs = std::filesystem;

const fs::path kBinary = ankletune::test::AnkletuneBinary();
const std::vector<std::string> kStages = {"generate", "fit_lut", "analyze", "compare", "tune",
                                          "export",   "push",    "report",  "summary"};

using Result = ankletune::test::CliResult;
using ankletune::test::RunAnkletune;

std::string Job(int generation) {
  std::ostringstream os;
  os << "[generate]\nsource = \"simulated\"\nseed = 3\nstrides = 200\nterrains_kn_per_m = [63.0]\n"
        "k_d_nm_per_deg = [10.0, 20.0]\n\n"
        "[fit_lut]\nsweeps = [\"" << ANKLETUNE_SOURCE_DIR << "/datasets/example/calibration_sweep.csv\"]\n\n"
        "[analyze]\n\n[compare]\nalpha = 0.05\n\n"
        "[tune]\nsource = \"logged\"\nevaluations = 8\nfresh_seeds = 2\n"
        "[tune.variables.K_d_nm_per_deg]\nlower = 8.0\nupper = 22.0\nstart = 15.0\n\n"
        "[export]\nformat = \"bin\"\nsubject = \"S1\"\ngeneration = " << generation << "\n\n"
        "[push]\niface = \"sim\"\nlog = true\n\n"
        "[report]\ntitle = \"reduced demo\"\n";
  return os.str();
}

// Reflected CRC-32 (polynomial 0xEDB88320, init and final xor 0xFFFFFFFF),
// written bit by bit here as an independent reference for the image seal.
uint32_t Crc32(const std::string& bytes, size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= static_cast<uint8_t>(bytes[i]);
    for (int b = 0; b < 8; ++b) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return crc ^ 0xFFFFFFFFu;
}

bool Has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

class RunJobTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kBinary)) GTEST_SKIP() << kBinary << " not built";
    // One directory per test: ctest runs the tests of this file in parallel.
    work_ = fs::path(ANKLETUNE_BINARY_DIR) / "tests" / "e2e" /
            (std::string("run_test_work_") +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(work_);
    fs::create_directories(work_);
  }
  fs::path work_;
};

TEST_F(RunJobTest, ChainsCachesAndRerunsOnlyDownstreamStages) {
  const fs::path job = work_ / "job.toml";
  const fs::path out = work_ / "out";
  datasets::WriteFileAtomic(job, Job(1));

  const Result first = RunAnkletune("run '" + job.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  for (const auto& s : kStages) {
    EXPECT_TRUE(Has(first.output, s + ": ran")) << s << "\n" << first.output;
    EXPECT_TRUE(fs::exists(out / s / "stamp.txt")) << s;
    // README: every stage directory says what it ran, in-process stages too.
    ASSERT_TRUE(fs::exists(out / s / "log.txt")) << s;
    EXPECT_FALSE(datasets::ReadFile(out / s / "log.txt").empty()) << s;
  }
  EXPECT_TRUE(Has(datasets::ReadFile(out / "generate" / "log.txt"), "tc_"));

  // The report opens with the job's title and embeds its figures.
  const std::string html = datasets::ReadFile(out / "report" / "out" / "report.html");
  EXPECT_TRUE(Has(html, "reduced demo"));
  EXPECT_TRUE(Has(html, "<svg") || Has(html, "data:image/png;base64,"));
  EXPECT_TRUE(fs::exists(out / "report" / "out" / "report.md"));

  // Each stage's outputs.
  for (const char* session : {"tc_63", "ac10_63", "ac20_63"}) {
    EXPECT_TRUE(fs::exists(out / "generate" / session / "session.toml")) << session;
    EXPECT_TRUE(fs::exists(out / "analyze" / session / "analysis.json")) << session;
  }
  EXPECT_TRUE(Has(datasets::ReadFile(out / "generate" / "ac20_63" / "session.toml"), "63"));
  EXPECT_TRUE(fs::exists(out / "fit_lut" / "out" / "lut.json"));
  EXPECT_TRUE(fs::exists(out / "compare" / "out" / "comparison.json"));
  const std::string result = datasets::ReadFile(out / "tune" / "out" / "result.json");
  EXPECT_TRUE(Has(result, "\"optimum\""));
  const std::string summary = datasets::ReadFile(out / "summary" / "summary.md");
  EXPECT_TRUE(Has(summary, "| 63 kN/m | tuned |")) << summary;
  EXPECT_TRUE(Has(summary, "| 63 kN/m | TC (baseline) |")) << summary;
  EXPECT_TRUE(Has(first.output, "| 63 kN/m | tuned |"));
  // One stride rule (gait/README.md), stated in every stage's output that
  // cuts sessions into strides: analyze, compare, tune (result.json and its
  // stdout), report and summary.
  const std::string rule = "first min(25, n - 175) of n detected strides dropped as transients "
                           "(none when n <= 175), next 175 usable strides kept";
  for (const fs::path& f : {out / "analyze" / "log.txt", out / "analyze" / "tc_63" / "analysis.json",
                            out / "compare" / "out" / "comparison.md", out / "compare" / "out" / "comparison.json",
                            out / "tune" / "out" / "result.json", out / "tune" / "log.txt",
                            out / "report" / "out" / "report.md", out / "summary" / "summary.md"})
    EXPECT_TRUE(Has(datasets::ReadFile(f), rule)) << f << " does not state the stride rule";

  // The exported image is the block sealed with its CRC-32, then the
  // 16-byte firmware-range trailer sealed with the CRC-32 of all before it;
  // the push report and the candump log name the block's CRC.
  const std::string image = datasets::ReadFile(out / "export" / "params.bin");
  constexpr size_t kTrailerBytes = 16;
  const size_t block = controllers::kParameterBlockSize;
  ASSERT_EQ(image.size(), block + kTrailerBytes);
  auto le32 = [&](size_t at) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<uint8_t>(image[at + static_cast<size_t>(i)]);
    return v;
  };
  const uint32_t crc = Crc32(image, block - 4);
  EXPECT_EQ(crc, le32(block - 4));
  EXPECT_EQ(image.substr(block, 4), "ATFC");
  EXPECT_EQ(Crc32(image, image.size() - 4), le32(image.size() - 4));
  char hex[16], le[16];
  std::snprintf(hex, sizeof hex, "%08X", static_cast<unsigned>(crc));
  std::snprintf(le, sizeof le, "%02X%02X%02X%02X", crc & 0xFFu, (crc >> 8) & 0xFFu,
                (crc >> 16) & 0xFFu, (crc >> 24) & 0xFFu);
  const std::string pushed = datasets::ReadFile(out / "push" / "params.push.txt");
  EXPECT_TRUE(Has(pushed, std::string("CRC 0x") + hex)) << pushed;
  EXPECT_TRUE(Has(pushed, "generation 1")) << pushed;
  const std::string candump = datasets::ReadFile(out / "push" / "params.candump.log");
  constexpr size_t kMinFrames = 100;   // an image of ~12 kB takes ~2000 frames
  size_t frames = 0;
  for (char c : candump) frames += c == '\n' ? 1 : 0;
  EXPECT_GT(frames, kMinFrames);
  EXPECT_TRUE(Has(candump, le)) << "candump log never carries the image CRC " << le;

  // Unchanged inputs: every stage cached.
  const Result second = RunAnkletune("run '" + job.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(second.exit_code, 0) << second.output;
  for (const auto& s : kStages) EXPECT_TRUE(Has(second.output, s + ": cached")) << s << "\n" << second.output;

  // A new generation number: only export and push run again.
  datasets::WriteFileAtomic(job, Job(2));
  const Result third = RunAnkletune("run '" + job.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(third.exit_code, 0) << third.output;
  for (const auto& s : kStages) {
    const bool downstream = s == "export" || s == "push";
    EXPECT_TRUE(Has(third.output, s + (downstream ? ": ran" : ": cached"))) << s << "\n" << third.output;
  }
  EXPECT_TRUE(Has(datasets::ReadFile(out / "push" / "params.push.txt"), "generation 2"));
  EXPECT_TRUE(Has(datasets::ReadFile(out / "export" / "params.export.txt"), "generation 2"));
}

TEST_F(RunJobTest, FailedStageStopsTheJobAndKeepsWhatCompleted) {
  const fs::path bad = work_ / "bad_sweep.csv";
  datasets::WriteFileAtomic(bad, "this,is,not\na,sweep,file\n");
  const fs::path job = work_ / "job.toml";
  datasets::WriteFileAtomic(job,
                            "[generate]\nsource = \"simulated\"\nstrides = 20\nterrains_kn_per_m = [25.0]\n"
                            "k_d_nm_per_deg = [15.0]\n[fit_lut]\nsweeps = [\"bad_sweep.csv\"]\n");
  const fs::path out = work_ / "out";
  const Result r = RunAnkletune("run '" + job.string() + "' --out '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(Has(r.output, "stage fit_lut failed")) << r.output;
  EXPECT_TRUE(Has(r.output, "bad_sweep.csv")) << r.output;
  EXPECT_TRUE(fs::exists(out / "generate" / "stamp.txt"));
  EXPECT_TRUE(fs::exists(out / "generate" / "tc_25" / "session.toml"));
  EXPECT_FALSE(fs::exists(out / "fit_lut" / "stamp.txt"));
}

TEST_F(RunJobTest, UnknownKeyIsAnErrorNamingIt) {
  const fs::path job = work_ / "job.toml";
  datasets::WriteFileAtomic(job, "[generate]\nstrides = 200\nstrid = 3\n");
  const Result r = RunAnkletune("run '" + job.string() + "' --out '" + (work_ / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(Has(r.output, "generate.strid")) << r.output;
  EXPECT_TRUE(Has(r.output, "unknown key")) << r.output;
  EXPECT_FALSE(fs::exists(work_ / "out" / "generate"));
}

TEST_F(RunJobTest, UnknownGenerateSourceIsAnErrorBeforeAnythingRuns) {
  const fs::path job = work_ / "job.toml";
  datasets::WriteFileAtomic(job, "[generate]\nsource = \"kinematic\"\nstrides = 200\n");
  const Result r = RunAnkletune("run '" + job.string() + "' --out '" + (work_ / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(Has(r.output, "generate.source")) << r.output;
  EXPECT_TRUE(Has(r.output, "kinematic")) << r.output;
  EXPECT_FALSE(fs::exists(work_ / "out" / "generate"));
}

TEST_F(RunJobTest, BadBaseSimulationConfigIsAnErrorBeforeAnythingRuns) {
  datasets::WriteFileAtomic(work_ / "base.toml", "[trial]\nstride = 3\n");
  const fs::path job = work_ / "job.toml";
  datasets::WriteFileAtomic(job, "[generate]\nsim_config = \"base.toml\"\nstrides = 20\n");
  const Result r = RunAnkletune("run '" + job.string() + "' --out '" + (work_ / "out").string() + "'");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_TRUE(Has(r.output, "trial.stride")) << r.output;
  EXPECT_FALSE(Has(r.output, "generate: running")) << r.output;
  EXPECT_FALSE(fs::exists(work_ / "out" / "generate"));
}

}  // namespace
