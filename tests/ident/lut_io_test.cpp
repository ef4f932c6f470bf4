// LUT output files: exact columns and keys, values as fitted, provenance
// hashes, LoadLutJson returning the tables the fit produced, clear errors on
// malformed files, and no partial output on failure.
#include "ident/lut_io.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "ankletune_version.h"
#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"
#include "datasets/csv_table.h"
#include "datasets/input_error.h"
#include "datasets/sweep_io.h"
#include "datasets/units.h"
#include "tests/ident/lut_test_sweeps.h"

namespace ankletune::ident {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kPrintedRelTolerance = 1e-8;   // %.9g in the files
constexpr float kFloatRelTolerance = 1e-6f;     // unit conversion round trip

class LutIo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("lut_io_test_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    const fs::path sweep_path = *dir_ / "sweep.csv";
    datasets::WriteSweep(sweep_path, testing::MakeSweep(testing::AcceptanceSweepOptions(6000, 3)));
    LutFitOptions o;
    o.grid_x = 10;
    o.grid_y = 8;
    result_ = new LutFitResult(FitLut({datasets::ReadSweep(sweep_path)}, o));
    WriteLutOutputs(*dir_ / "out", *result_);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete result_;
    delete dir_;
  }
  static fs::path* dir_;
  static LutFitResult* result_;
};
fs::path* LutIo::dir_ = nullptr;
LutFitResult* LutIo::result_ = nullptr;

bool Near(double a, double b, double rel) { return std::abs(a - b) <= rel * (1.0 + std::abs(b)); }

TEST_F(LutIo, WritesExactlyTheFiveFiles) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(*dir_ / "out")) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  // and the manifest that marks the directory as this command's (datasets/output_guard.h)
  EXPECT_EQ(names, (std::vector<std::string>{".ankletune-output", "fit_report.json", "lut.json", "lut1.csv", "lut2.csv", "lut3.csv"}));
}

TEST_F(LutIo, CsvColumnsAndValues) {
  const LutFitResult& r = *result_;
  const auto t1 = datasets::ReadCsv(*dir_ / "out" / "lut1.csv");
  EXPECT_EQ(t1.header, (std::vector<std::string>{"motor_position_mm", "ankle_angle_deg", "moment_nm", "std_err_nm", "covered"}));
  ASSERT_EQ(t1.rows(), static_cast<size_t>(r.lut1.x.count) * r.lut1.y.count);
  for (size_t k = 0; k < t1.rows(); ++k) {
    const int i = static_cast<int>(k) / r.lut1.y.count, j = static_cast<int>(k) % r.lut1.y.count;
    EXPECT_TRUE(Near(t1.columns[0][k], datasets::units::MToMm(static_cast<double>(controllers::AxisNode(r.lut1.x, i))), kPrintedRelTolerance));
    EXPECT_TRUE(Near(t1.columns[1][k], datasets::units::RadToDeg(static_cast<double>(controllers::AxisNode(r.lut1.y, j))), kPrintedRelTolerance));
    EXPECT_TRUE(Near(t1.columns[2][k], static_cast<double>(r.lut1.values[k]), kPrintedRelTolerance));
    EXPECT_TRUE(Near(t1.columns[3][k], static_cast<double>(r.lut1_std_err_nm[k]), kPrintedRelTolerance));
    EXPECT_EQ(t1.columns[4][k], r.lut1_covered[k] ? 1.0 : 0.0);
  }
  const auto t2 = datasets::ReadCsv(*dir_ / "out" / "lut2.csv");
  EXPECT_EQ(t2.header, (std::vector<std::string>{"motor_position_mm", "ankle_angle_deg"}));
  EXPECT_EQ(t2.rows(), static_cast<size_t>(r.lut2.x.count));
  const auto t3 = datasets::ReadCsv(*dir_ / "out" / "lut3.csv");
  EXPECT_EQ(t3.header, (std::vector<std::string>{"ankle_angle_deg", "moment_nm", "motor_position_mm"}));
  ASSERT_EQ(t3.rows(), static_cast<size_t>(r.lut3.x.count) * r.lut3.y.count);
  for (size_t k = 0; k < t3.rows(); ++k)
    EXPECT_TRUE(Near(t3.columns[2][k], datasets::units::MToMm(static_cast<double>(r.lut3.values[k])), kPrintedRelTolerance));
}

TEST_F(LutIo, ReportKeysVersionAndInputHash) {
  const json rep = json::parse(datasets::ReadFile(*dir_ / "out" / "fit_report.json"));
  for (const char* key : {"n_samples", "n_outliers", "rms_nm", "mae_nm", "cv_rms_nm", "smoothness_weight",
                          "min_dM_dx", "hysteresis_gap_nm", "inversion_max_err_nm", "cv_curve"})
    EXPECT_TRUE(rep.contains(key)) << key;
  EXPECT_EQ(rep["n_samples"].get<size_t>(), result_->report.n_samples);
  EXPECT_DOUBLE_EQ(rep["min_dM_dx"].get<double>(), result_->report.min_dM_dx_nm_per_m * 1e-3);
  const std::string hash = datasets::Fnv1a64Hex(datasets::ReadFile(*dir_ / "sweep.csv"));
  for (const char* file : {"fit_report.json", "lut.json"}) {
    const json j = json::parse(datasets::ReadFile(*dir_ / "out" / file));
    EXPECT_EQ(j["tool_version"].get<std::string>(), ANKLETUNE_VERSION) << file;
    ASSERT_EQ(j["inputs"].size(), 1u) << file;
    EXPECT_EQ(j["inputs"][0]["fnv1a64"].get<std::string>(), hash) << file;
  }
}

TEST_F(LutIo, LoadLutJsonReturnsTheFittedTables) {
  const LutTables t = LoadLutJson(*dir_ / "out" / "lut.json");
  auto same_axis = [](const controllers::LutAxis& a, const controllers::LutAxis& b) {
    EXPECT_EQ(a.count, b.count);
    EXPECT_NEAR(a.min, b.min, kFloatRelTolerance * (1.0f + std::abs(b.min)));
    EXPECT_NEAR(a.step, b.step, kFloatRelTolerance * std::abs(b.step));
  };
  const LutFitResult& r = *result_;
  same_axis(t.lut1.x, r.lut1.x);
  same_axis(t.lut1.y, r.lut1.y);
  same_axis(t.lut2.x, r.lut2.x);
  same_axis(t.lut3.x, r.lut3.x);
  same_axis(t.lut3.y, r.lut3.y);
  for (int k = 0; k < r.lut1.x.count * r.lut1.y.count; ++k)
    EXPECT_NEAR(t.lut1.values[k], r.lut1.values[k], kFloatRelTolerance * (1.0f + std::abs(r.lut1.values[k])));
  for (int k = 0; k < r.lut2.x.count; ++k)
    EXPECT_NEAR(t.lut2.values[k], r.lut2.values[k], kFloatRelTolerance);
  for (int k = 0; k < r.lut3.x.count * r.lut3.y.count; ++k)
    EXPECT_NEAR(t.lut3.values[k], r.lut3.values[k], kFloatRelTolerance * std::abs(r.lut3.values[k]) + 1e-9f);
  // The device evaluates the loaded table as the fitted one.
  const float x = 0.001f, q = 0.05f;
  EXPECT_NEAR(controllers::Evaluate(t.lut1, x, q, controllers::Interpolation::kCubic).value,
              controllers::Evaluate(r.lut1, x, q, controllers::Interpolation::kCubic).value, 1e-4f);
}

std::string LoadError(const fs::path& path, const std::string& text) {
  datasets::WriteFileAtomic(path, text);
  try {
    LoadLutJson(path);
  } catch (const datasets::InputError& e) {
    return e.what();
  }
  return "";
}

TEST_F(LutIo, MalformedLutJsonNamesTheField) {
  json j = json::parse(datasets::ReadFile(*dir_ / "out" / "lut.json"));
  const fs::path bad = *dir_ / "bad.json";
  json a = j;
  a.erase("lut2");
  EXPECT_NE(LoadError(bad, a.dump()).find("field 'lut2': missing"), std::string::npos);
  json b = j;
  b["lut1"]["x"]["count"] = 40;
  EXPECT_NE(LoadError(bad, b.dump()).find("field 'lut1.x.count'"), std::string::npos);
  json c = j;
  c["lut3"]["y"]["quantity"] = "moment_kNm";
  EXPECT_NE(LoadError(bad, c.dump()).find("lut3.y.quantity"), std::string::npos);
  json d = j;
  d["lut1"]["moment_nm"].erase(0);
  EXPECT_NE(LoadError(bad, d.dump()).find("lut1.moment_nm"), std::string::npos);
  EXPECT_NE(LoadError(bad, "{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(LoadError(bad, R"({"format": "other"})").find("field 'format'"), std::string::npos);
}

TEST_F(LutIo, FailedWriteLeavesNothing) {
  const fs::path blocker = *dir_ / "a_file";
  datasets::WriteFileAtomic(blocker, "x");
  EXPECT_ANY_THROW(WriteLutOutputs(blocker / "out", *result_));
  EXPECT_FALSE(fs::exists(blocker / "out"));
  size_t entries = 0;
  for (const auto& e : fs::directory_iterator(*dir_)) entries += e.path().filename().string().find("tmp") != std::string::npos;
  EXPECT_EQ(entries, 0u);
}

}  // namespace
}  // namespace ankletune::ident
