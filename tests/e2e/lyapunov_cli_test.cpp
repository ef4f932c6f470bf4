// `ankletune lyapunov` through the built binary, on the case: a
// 15 000-sample gait-like series (150 strides × 100 samples, the stride
// model of tests/gait/stability_signals.h) written to a CSV.
//   - `--strides 150` on a column that already holds 150 × 100 samples
//     resamples nothing: λ_S, λ_L, τ and d are those of the column itself
//     (the end point excluded; it used to take the last sample as the end
//     of stride 150 and move λ_S by +41 %).
//   - `--exclusion 0` is a Theiler window of 0 samples, reported as such in
//     the JSON (it used to become one stride, 100).
// Skipped when the binary has not been built.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/e2e/ankletune_cli.h"
#include "tests/gait/stability_signals.h"

namespace {

namespace fs = std::filesystem;

using ankletune::test::AnkletuneBinary;
using ankletune::test::RunAnkletune;

class LyapunovCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(AnkletuneBinary())) GTEST_SKIP() << "ankletune binary not built: " << AnkletuneBinary();
    // One folder per test: ctest runs the tests of this file in parallel.
    dir_ = fs::path(ANKLETUNE_BINARY_DIR) /
           ("e2e_lyapunov_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    series_ = dir_ / "series.csv";
    std::ofstream out(series_);
    out << "v\n";
    out.precision(17);
    for (double x : ankletune::gait::testing::GaitLikeVelocity(150, 100, {0.01, 0.10, 0.01, 0.035},
                                                               0.02, 0.002, 30)) {
      out << x << "\n";
    }
  }
  void TearDown() override { fs::remove_all(dir_); }

  nlohmann::json Json(const std::string& extra) {
    const auto r = RunAnkletune("lyapunov '" + series_.string() +
                               "' --column v --samples-per-stride 100 --json " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(r.output, nullptr, false);
  }

  fs::path dir_, series_;
};

TEST_F(LyapunovCli, StridesOfKTimesNSamplesChangeNothing) {
  const nlohmann::json direct = Json("");
  const nlohmann::json resampled = Json("--strides 150");
  ASSERT_TRUE(direct.is_object() && resampled.is_object());
  EXPECT_EQ(direct["n_points"], resampled["n_points"]);
  EXPECT_EQ(direct["delay"], resampled["delay"]);
  EXPECT_EQ(direct["dim"], resampled["dim"]);
  EXPECT_DOUBLE_EQ(resampled["lambda_s"].get<double>(), direct["lambda_s"].get<double>());
  EXPECT_DOUBLE_EQ(resampled["lambda_l"].get<double>(), direct["lambda_l"].get<double>());
  std::printf("15000-sample gait-like series: lambda_s %.4f (column) %.4f (--strides 150), "
              "lambda_l %.4f / %.4f\n",
              direct["lambda_s"].get<double>(), resampled["lambda_s"].get<double>(),
              direct["lambda_l"].get<double>(), resampled["lambda_l"].get<double>());
}

TEST_F(LyapunovCli, ExclusionZeroIsZeroInTheJson) {
  EXPECT_EQ(Json("")["exclusion_samples"].get<long long>(), 100);  // unset: one stride
  EXPECT_EQ(Json("--exclusion 0")["exclusion_samples"].get<long long>(), 0);
  EXPECT_EQ(Json("--exclusion 7")["exclusion_samples"].get<long long>(), 7);
}

}  // namespace
