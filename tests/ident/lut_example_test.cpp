// The shipped example sweep (datasets/example/calibration_sweep.csv) fits to
// the truth it was generated from (controllers::SeaAnkleMoment) within the
// issue 4 acceptance bound. Setting ANKLETUNE_WRITE_EXAMPLE_SWEEP=1
// regenerates the file first (the only way it is made).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "controllers/lut.h"
#include "datasets/sweep_io.h"
#include "ident/lut_fit.h"
#include "tests/ident/lut_test_sweeps.h"

namespace ankletune::ident {
namespace {

namespace fs = std::filesystem;

constexpr size_t kExampleSamples = 15000;
constexpr uint64_t kExampleSeed = 2026;
constexpr double kMaxTruthRmsNm = 0.3;
constexpr uintmax_t kMaxFileBytes = 1u << 20;

fs::path ExamplePath() {
  return fs::path(ANKLETUNE_SOURCE_DIR) / "datasets" / "example" / "calibration_sweep.csv";
}

TEST(LutExample, RegenerateWhenAsked) {
  const char* flag = std::getenv("ANKLETUNE_WRITE_EXAMPLE_SWEEP");
  if (flag == nullptr || std::string(flag) != "1") GTEST_SKIP() << "set ANKLETUNE_WRITE_EXAMPLE_SWEEP=1 to regenerate";
  auto sweep = testing::MakeSweep(testing::AcceptanceSweepOptions(kExampleSamples, kExampleSeed));
  sweep.source = ExamplePath().string();
  fs::create_directories(ExamplePath().parent_path());
  datasets::WriteSweep(ExamplePath(), sweep);
}

TEST(LutExample, ShippedSweepFitsItsTruth) {
  ASSERT_TRUE(fs::exists(ExamplePath())) << ExamplePath();
  EXPECT_LT(fs::file_size(ExamplePath()), kMaxFileBytes);
  datasets::SweepReadReport report;
  const auto sweep = datasets::ReadSweep(ExamplePath(), &report);
  EXPECT_EQ(report.rows, kExampleSamples);
  EXPECT_TRUE(report.has_branch);
  const LutFitResult r = FitLut({sweep}, LutFitOptions{});
  double sse = 0.0;
  size_t n = 0;
  for (int i = 0; i < r.lut1.x.count; ++i)
    for (int j = 0; j < r.lut1.y.count; ++j) {
      const size_t k = static_cast<size_t>(i) * r.lut1.y.count + j;
      if (!r.lut1_covered[k]) continue;
      const double e = static_cast<double>(r.lut1.values[k]) -
                       testing::TruthMoment(static_cast<double>(controllers::AxisNode(r.lut1.x, i)),
                                            static_cast<double>(controllers::AxisNode(r.lut1.y, j)));
      sse += e * e;
      ++n;
    }
  EXPECT_LE(std::sqrt(sse / n), kMaxTruthRmsNm);
  EXPECT_NEAR(r.report.hysteresis_gap_nm, 1.0, 0.15);
  EXPECT_FALSE(r.inputs.empty());
  EXPECT_EQ(r.inputs[0].fnv1a64.size(), 16u);
}

}  // namespace
}  // namespace ankletune::ident
