// Tests of gait/controlled_dorsiflexion: a stance whose strike and toe-off,
// computed from a grid, land a rounding step beside the prosthesis log's
// decimal stamps (0.1 + 0.2 = 0.30000000000000004 after the 0.30 stamp,
// 0.7 + 0.1 = 0.7999999999999999 before the 0.80 stamp). Both events' own
// samples belong to the stance: the phase runs from 0 % to 100 % of it, and
// the slope is the least-squares slope over exactly those 51 samples,
// computed here by the normal equations.
#include "gait/controlled_dorsiflexion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "datasets/units.h"

namespace ankletune::gait {
namespace {

constexpr double kPercentTolerance = 1e-9;
constexpr double kSlopeTolerance = 1e-9;

TEST(ControlledDorsiflexion, EventsARoundingStepFromAStampKeepTheirSamples) {
  PreprocessedSession pre;
  for (int i = 0; i <= 100; ++i) {
    char stamp[16];
    std::snprintf(stamp, sizeof stamp, "%.2f", 0.01 * i);
    pre.prosthesis_time_s.push_back(std::strtod(stamp, nullptr));
  }
  // Angle: plantarflexed most at the strike sample (0.30 s), then rising to
  // its dorsiflexion peak at the toe-off sample (0.80 s); moment nonlinear
  // in the angle, so one sample more or less changes the slope.
  std::vector<double> deg, nm;
  for (const double t : pre.prosthesis_time_s) {
    double a = -5.0 + 40.0 * (t - 0.30);
    if (t < 0.295) a = 0.0;
    if (t > 0.805) a = 0.0;
    deg.push_back(a);
    nm.push_back(0.1 * a * a + 2.0 * a);
    pre.ankle_angle_rad.push_back(a / datasets::units::kDegPerRad);
    pre.ankle_moment_nm.push_back(nm.back());
  }
  const double strike_s = 0.1 + 0.2, toe_off_s = 0.7 + 0.1;
  ASSERT_GT(strike_s, pre.prosthesis_time_s[30]);
  ASSERT_LT(toe_off_s, pre.prosthesis_time_s[80]);
  const auto j = ControlledDorsiflexionJson(pre, {{strike_s, toe_off_s}}, "test", 0);
  ASSERT_TRUE(j["computed"].get<bool>()) << j.dump();
  const double stance_s = toe_off_s - strike_s;
  EXPECT_NEAR(j["phase_start_pct_of_stance"].get<double>(),
              100.0 * (pre.prosthesis_time_s[30] - strike_s) / stance_s, kPercentTolerance);
  EXPECT_NEAR(j["phase_end_pct_of_stance"].get<double>(),
              100.0 * (pre.prosthesis_time_s[80] - strike_s) / stance_s, kPercentTolerance);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = 51;
  for (int i = 30; i <= 80; ++i) {
    sx += deg[i];
    sy += nm[i];
    sxx += deg[i] * deg[i];
    sxy += deg[i] * nm[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  EXPECT_NEAR(j["per_stance_nm_per_deg"][0].get<double>(), slope, kSlopeTolerance);
}

}  // namespace
}  // namespace ankletune::gait
