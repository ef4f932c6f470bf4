#include "datasets/validate.h"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "datasets/example_session.h"
#include "datasets/input_error.h"
#include "datasets/session_io.h"
#include "datasets/sweep_io.h"
#include "tests/datasets/dataset_test_util.h"

namespace ankletune::datasets {
namespace {

namespace fs = std::filesystem;
using testing::ReplaceInFile;
using testing::ScratchDir;
using testing::WriteText;

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// Everything under `dir`, to check validate writes nothing.
std::vector<fs::path> Tree(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ValidateTest, SessionSummaryListsRatesChannelsAndGaps) {
  ScratchDir tmp;
  WriteSession(tmp.path() / "s", MakeExampleSession());
  const auto before = Tree(tmp.path());
  const std::string summary = ValidatePath(tmp.path() / "s");
  EXPECT_EQ(Tree(tmp.path()), before);
  // 6 s at 100 Hz = 601 frames; 65 Hz = 391 samples; 8 markers.
  EXPECT_TRUE(Contains(summary, "markers.csv: 601 frames, 6.00 s, 100 Hz (measured 100.00)"))
      << summary;
  EXPECT_TRUE(Contains(summary, "8 markers (24 channels): LASI RASI LPSI RPSI LHEE RHEE LTOE RTOE"))
      << summary;
  EXPECT_TRUE(Contains(summary, "prosthesis.csv: 601 samples")) << summary;
  EXPECT_TRUE(Contains(summary, "cop.csv: 391 samples, 6.00 s, 65 Hz")) << summary;
  EXPECT_TRUE(Contains(summary, "marker gaps: 1 filled (5 frames), 1 left as NaN (20 frames)"))
      << summary;
  EXPECT_TRUE(Contains(summary, "RTOE at 3.000 s (frame 300), 20 frames")) << summary;
  EXPECT_TRUE(Contains(summary, "terrain left 63 kN/m, right 63 kN/m")) << summary;
  // The same through session.toml.
  EXPECT_EQ(ValidatePath(tmp.path() / "s" / "session.toml").substr(summary.find('\n')),
            summary.substr(summary.find('\n')));
}

TEST(ValidateTest, SweepSummaryCountsNaNRows) {
  ScratchDir tmp;
  std::string text = "time_s,motor_position_mm,ankle_angle_deg,moment_nm\n";
  for (int i = 0; i < 20; ++i) {
    text += std::to_string(0.01 * i) + "," + std::to_string(10 + i) + ",";
    text += (i == 4 || i == 9) ? "" : std::to_string(-5 + i);
    text += "," + std::to_string(2 * i) + "\n";
  }
  WriteText(tmp.path() / "sweep.csv", text);
  const std::string summary = ValidatePath(tmp.path() / "sweep.csv");
  EXPECT_TRUE(Contains(summary, "20 rows, 0.19 s, 100.00 Hz")) << summary;
  EXPECT_TRUE(Contains(summary, "NaN rows (skipped by the fit): 2 (lines 6 11)")) << summary;
  EXPECT_TRUE(Contains(summary, "motor position 10.000..29.000 mm")) << summary;
}

TEST(ValidateTest, BundledExamplesAreAccepted) {
  const fs::path examples = fs::path(ANKLETUNE_SOURCE_DIR) / "datasets" / "example";
  const std::string session = ValidatePath(examples / "session_example");
  EXPECT_TRUE(Contains(session, "session_example: OK")) << session;
  const fs::path sweep = examples / "calibration_sweep.csv";
  if (!fs::exists(sweep)) GTEST_SKIP() << sweep << " not there yet (made by ident/)";
  const std::string summary = ValidatePath(sweep);
  EXPECT_TRUE(Contains(summary, "calibration_sweep.csv: OK")) << summary;
}

TEST(ValidateTest, ErrorsArePrecise) {
  ScratchDir tmp;
  EXPECT_INPUT_ERROR(ValidatePath(tmp.path() / "absent"), "absent: no such file or directory");
  WriteText(tmp.path() / "x.txt", "hello");
  EXPECT_INPUT_ERROR(ValidatePath(tmp.path() / "x.txt"), "expected a session directory");
  WriteSession(tmp.path() / "s", MakeExampleSession());
  ReplaceInFile(tmp.path() / "s" / "markers.csv", "RHEE_z_mm", "RHEE_z_cm");
  EXPECT_INPUT_ERROR(ValidatePath(tmp.path() / "s"), "markers.csv:1: column",
                     "'RHEE_z_cm': unit 'cm', expected 'mm'");
}

TEST(ValidateTest, MeasuredRateIsTheMedianStep) {
  // One dropped frame does not change the median step.
  EXPECT_NEAR(MeasuredRateHz({0.0, 0.01, 0.02, 0.04, 0.05, 0.06}), 100.0, 1e-9);
  EXPECT_EQ(MeasuredRateHz({1.0}), 0.0);
}

// Runs a shell command; returns its exit status and stdout+stderr.
int RunShell(const std::string& cmd, std::string* output) {
  FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  size_t n = 0;
  while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) output->append(buf, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(ValidateCliTest, BadSessionExitsOneWithTheMessageAndWritesNothing) {
  const fs::path exe = fs::path(ANKLETUNE_BINARY_DIR) / "app" / "ankletune";
  if (!fs::exists(exe)) GTEST_SKIP() << exe << " not built";
  ScratchDir tmp;
  WriteSession(tmp.path() / "s", MakeExampleSession());
  std::string ok;
  EXPECT_EQ(RunShell(exe.string() + " validate " + (tmp.path() / "s").string(), &ok), 0) << ok;
  EXPECT_TRUE(Contains(ok, "marker gaps: 1 filled")) << ok;

  ReplaceInFile(tmp.path() / "s" / "prosthesis.csv", "\n0.100000,", "\n0.090000,");
  const auto before = Tree(tmp.path());
  std::string out;
  EXPECT_EQ(RunShell(exe.string() + " validate " + (tmp.path() / "s").string(), &out), 1);
  EXPECT_TRUE(Contains(out, "ankletune validate: error: ")) << out;
  EXPECT_TRUE(Contains(out, "prosthesis.csv:12: column 'time_s': duplicated time stamp 0.09"))
      << out;
  EXPECT_EQ(Tree(tmp.path()), before);
}

}  // namespace
}  // namespace ankletune::datasets
