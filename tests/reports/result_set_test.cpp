#include "reports/result_set.h"

#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include <gtest/gtest.h>

#include "datasets/input_error.h"

namespace ankletune::reports {
namespace {

std::filesystem::path Fresh(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("ankletune_reports_rs_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

void Put(const std::filesystem::path& p, const std::string& s) { std::ofstream(p) << s; }

TEST(DetectResults, EachKind) {
  const auto d = Fresh("kinds");
  Put(d / "analysis.json", R"({"session": {}})");
  Put(d / "comparison.json", R"({"trials": []})");
  Put(d / "lut.json", R"({"lut1": {}})");
  Put(d / "fit_report.json", R"({"rms_nm": 0.5})");
  Put(d / "result.json", R"({"runs": []})");
  const ResultDir r = DetectResults(d);
  EXPECT_TRUE(r.Has(ResultKind::kAnalysis));
  EXPECT_TRUE(r.Has(ResultKind::kComparison));
  EXPECT_TRUE(r.Has(ResultKind::kLut));
  EXPECT_TRUE(r.Has(ResultKind::kTuning));
  EXPECT_EQ(r.fit_report["rms_nm"].get<double>(), 0.5);
  const auto only = Fresh("only_lut");
  Put(only / "lut.json", "{}");
  const ResultDir l = DetectResults(only);
  ASSERT_EQ(l.kinds.size(), 1u);
  EXPECT_EQ(l.kinds[0], ResultKind::kLut);
  EXPECT_TRUE(l.fit_report.is_null());
}

std::string ErrorOf(const std::filesystem::path& d) {
  try {
    DetectResults(d);
  } catch (const datasets::InputError& e) {
    return e.what();
  }
  return "";
}

TEST(DetectResults, UnreadableOrEmptyDirectoryIsAnError) {
  EXPECT_NE(ErrorOf("/nonexistent/ankletune_results").find("not a readable result directory"), std::string::npos);
  EXPECT_NE(ErrorOf(Fresh("empty")).find("holds none of"), std::string::npos);
  const auto f = Fresh("file") / "x";
  Put(f, "1");
  EXPECT_NE(ErrorOf(f).find("not a readable result directory"), std::string::npos);
}

TEST(DetectResults, BadJsonNamesFileLineColumn) {
  const auto d = Fresh("bad");
  Put(d / "analysis.json", "{\n  \"a\": 1,\n  oops\n}");
  const std::string e = ErrorOf(d);
  EXPECT_NE(e.find("analysis.json:3:"), std::string::npos) << e;
  const auto w = Fresh("wrong");
  Put(w / "result.json", "{\"x\": 1}");
  EXPECT_NE(ErrorOf(w).find("'runs' missing"), std::string::npos);
}

// A stage's output is named by its stage, not by the generic "out" every
// `ankletune run` stage writes into.
TEST(ResultDirLabel, AStagesOutIsNamedByItsStage) {
  ResultDir r;
  r.path = "/data/demo/tune/out";
  EXPECT_EQ(r.Label(), "tune");
  r.path = "/data/demo/tune/out/";
  EXPECT_EQ(r.Label(), "tune");
  r.path = "/data/jobs/run7";
  EXPECT_EQ(r.Label(), "run7");
  r.path = "out";
  EXPECT_EQ(r.Label(), "out");
}

}  // namespace
}  // namespace ankletune::reports
