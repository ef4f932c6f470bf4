// The phase-plane gait percent on real human tibia kinematics: Moore, Hnat
// & van den Bogert 2015 (PeerJ 3:e918), 60 s of treadmill walking, with the
// recorded left heel strikes as the independent reference. The sagittal
// tibia angle is hip flexion minus knee flexion (pelvis tilt ignored), its
// rate the gyro the device would measure.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "controllers/parameter_block.h"
#include "controllers/tibia_controller.h"
#include "tests/realdata.h"

namespace ankletune::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;
// Heel strike must land on the same gait percent stride after stride.
constexpr double kHeelStrikeSpreadPercent = 4.0;  // circular standard deviation
constexpr double kSettleS = 20.0;                  // estimator warm-up
// The phase origin (tibia furthest back, w = 0) is heel strike up to the
// shank's motion in early loading: the mean must sit within this of 0 %.
constexpr double kHeelStrikeOriginPercent = 10.0;

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  return out;
}

int Column(const std::vector<std::string>& header, const std::string& name) {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

TEST(TibiaRealData, HeelStrikeFallsOnARepeatableGaitPercent) {
  ANKLETUNE_REQUIRE_REALDATA(test::RealDataFile("moore2013_UnpertPre_data.csv"));
  ANKLETUNE_REQUIRE_REALDATA(test::RealDataFile("moore2013_UnpertPre_event.csv"));
  std::ifstream data(test::RealDataFile("moore2013_UnpertPre_data.csv"));
  std::ifstream events(test::RealDataFile("moore2013_UnpertPre_event.csv"));
  ASSERT_TRUE(data && events);

  std::string line;
  std::getline(data, line);
  const std::vector<std::string> header = SplitCsv(line);
  const int c_t = Column(header, "time");
  const int c_knee = Column(header, "LeftKneeFlexionAngle");
  const int c_hip = Column(header, "LeftHipFlexionAngle");
  ASSERT_GE(c_t, 0);
  ASSERT_GE(c_knee, 0);
  ASSERT_GE(c_hip, 0);
  std::vector<double> t, theta;
  while (std::getline(data, line)) {
    const std::vector<std::string> f = SplitCsv(line);
    t.push_back(std::stod(f[static_cast<size_t>(c_t)]));
    // Tibia angle, top of the shank forward positive: knee - hip flexion.
    theta.push_back(std::stod(f[static_cast<size_t>(c_knee)]) -
                    std::stod(f[static_cast<size_t>(c_hip)]));
  }
  ASSERT_GT(t.size(), 1000u);
  std::getline(events, line);
  const int c_lhs = Column(SplitCsv(line), "lhs");
  ASSERT_GE(c_lhs, 0);
  std::vector<double> heel_strikes;
  while (std::getline(events, line)) {
    const std::vector<std::string> f = SplitCsv(line);
    if (static_cast<int>(f.size()) > c_lhs && !f[static_cast<size_t>(c_lhs)].empty()) {
      heel_strikes.push_back(std::stod(f[static_cast<size_t>(c_lhs)]));
    }
  }
  ASSERT_GT(heel_strikes.size(), 30u);

  const ParameterBlock p = MakeDefaultParameterBlock();
  const TibiaTables tables{&p.gait_lut, &p.lut3, Interpolation::kLinear};
  TibiaController tc;
  std::vector<double> percent(t.size(), 0.0);
  for (size_t i = 1; i + 1 < t.size(); ++i) {
    const double gyro = (theta[i + 1] - theta[i - 1]) / (t[i + 1] - t[i - 1]);
    const float period = static_cast<float>(t[i] - t[i - 1]);
    percent[i] = static_cast<double>(
        tc.Step(p.tibia, tables, static_cast<float>(gyro), 0.0f, period).gait_percent);
  }
  // Circular mean and spread of the gait percent at the recorded strikes.
  double sx = 0.0, sy = 0.0;
  int n = 0;
  size_t k = 0;
  for (double hs : heel_strikes) {
    if (hs < kSettleS) continue;
    while (k + 1 < t.size() && t[k + 1] <= hs) ++k;
    if (k + 1 >= t.size()) break;
    const double phi = 2.0 * kPi * percent[k] / 100.0;
    sx += std::cos(phi);
    sy += std::sin(phi);
    ++n;
  }
  ASSERT_GT(n, 20);
  const double r = std::sqrt(sx * sx + sy * sy) / n;
  const double spread_percent = 100.0 * std::sqrt(-2.0 * std::log(r)) / (2.0 * kPi);
  double mean_percent = 100.0 * std::atan2(sy, sx) / (2.0 * kPi);
  if (mean_percent < 0.0) mean_percent += 100.0;
  std::printf("left heel strike at gait percent %.1f (circular sd %.2f %%, %d strides)\n",
              mean_percent, spread_percent, n);
  EXPECT_LT(spread_percent, kHeelStrikeSpreadPercent);
  const double from_origin = mean_percent > 50.0 ? 100.0 - mean_percent : mean_percent;
  EXPECT_LT(from_origin, kHeelStrikeOriginPercent);
}

}  // namespace
}  // namespace ankletune::controllers
