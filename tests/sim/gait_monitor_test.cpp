// GaitMonitor against series built in closed form: a double-hump stance
// force, a 40 ms unloading (a heel bounce) against a 20 ms one (contact
// chatter), a load on the other belt, a constant-power push-off and a
// sinusoidal CoM.
#include "sim/gait_monitor.h"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace ankletune::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDtS = 0.001;
constexpr double kWeightN = 600.0;

// A trial of left strides: stance from each strike, a swing without load,
// the events a lab's force plate would give.
struct Trial {
  GaitMonitor monitor{kWeightN, kDtS};
  std::vector<datasets::GaitEvent> events;
};

// Force in BW over the stance fraction s: f(s) = 0.75 + 0.35 sin^2(2 pi s)
// (peaks 1.10 at s = 0.25 and 0.75, valley 0.75 at s = 0.5), ramped over
// the first and last 10 % by a half-cosine so the load starts and ends at
// zero.
double StanceForceBw(double s) {
  const double core = 0.75 + 0.35 * std::pow(std::sin(2.0 * kPi * s), 2);
  if (s < 0.1) return core * 0.5 * (1.0 - std::cos(kPi * s / 0.1));
  if (s > 0.9) return core * 0.5 * (1.0 - std::cos(kPi * (1.0 - s) / 0.1));
  return core;
}

void AddStride(Trial* trial, double t0, double stance_s, double swing_s, double gap_at_s,
               double gap_s, double other_belt_n) {
  trial->events.push_back({t0, datasets::Side::kLeft, datasets::EventKind::kFootStrike});
  trial->events.push_back({t0 + stance_s, datasets::Side::kLeft, datasets::EventKind::kToeOff});
  const int n = static_cast<int>(std::lround((stance_s + swing_s) / kDtS));
  for (int i = 0; i < n; ++i) {
    const double t = i * kDtS;
    double own[2] = {0.0, 0.0}, other[2] = {0.0, 0.0};
    if (t <= stance_s) own[0] = StanceForceBw(t / stance_s) * kWeightN;
    if (t >= gap_at_s && t < gap_at_s + gap_s) own[0] = 0.0;
    if (t > 0.3 && t < 0.35) other[0] = other_belt_n;
    // Push-off: 50 N·m plantarflexion while the ankle plantarflexes at
    // 1 rad/s for 0.2 s (positive work 10 J, power 50 W); before it the
    // ankle dorsiflexes at 0.5 rad/s against 20 N·m for 0.3 s (-3 J).
    double moment = 0.0, rate = 0.0;
    if (t >= 0.1 && t < 0.4) { moment = 20.0; rate = 0.5; }
    if (t >= 0.5 && t < 0.7) { moment = 50.0; rate = -1.0; }
    const double com_z = 1.0 + 0.015 * std::sin(4.0 * kPi * t / (stance_s + swing_s));
    trial->monitor.Add(t0 + t, own, other, moment, rate, 20.0, com_z);
  }
}

TEST(GaitMonitor, DoubleHumpPeaksValleyWorkPowerAndExcursion) {
  Trial trial;
  for (int k = 0; k < 4; ++k) AddStride(&trial, 1.0 + 1.5 * k, 1.0, 0.5, -1.0, 0.0, 0.0);
  trial.events.push_back({7.0, datasets::Side::kLeft, datasets::EventKind::kFootStrike});
  const GaitChecks c = trial.monitor.Evaluate(trial.events);
  ASSERT_EQ(c.stances.size(), 4u);
  ASSERT_EQ(c.strides.size(), 4u);
  // 5 Hz zero-phase filtering of humps 0.5 s apart lowers the peaks and
  // raises the valley by a few per cent; the bounds are the filter's
  // attenuation at 2 Hz (the hump frequency), |H|^2 = 1 / (1 + (2/5)^4) = 0.975.
  EXPECT_NEAR(c.mean_first_peak_bw, 1.10, 0.02);
  EXPECT_NEAR(c.mean_second_peak_bw, 1.10, 0.02);
  EXPECT_NEAR(c.mean_valley_bw, 0.75, 0.02);
  EXPECT_EQ(c.unloaded_stances, 0);
  EXPECT_EQ(c.crossing_stances, 0);
  EXPECT_NEAR(c.mean_net_ankle_work_j, 10.0 - 3.0, 0.05);
  EXPECT_NEAR(c.mean_positive_ankle_work_j, 10.0, 0.05);
  EXPECT_NEAR(c.mean_negative_ankle_work_j, -3.0, 0.05);
  EXPECT_NEAR(c.mean_peak_ankle_power_w, 50.0, 1e-9);
  EXPECT_NEAR(c.mean_com_excursion_m, 0.030, 1e-4);
  EXPECT_NEAR(c.mean_stance_percent, 100.0 / 1.5, 0.1);
}

TEST(GaitMonitor, ABounceOf30MsUnloadsAStanceChatterDoesNot) {
  Trial bounce, chatter;
  AddStride(&bounce, 0.0, 1.0, 0.5, 0.2, 0.040, 0.0);
  AddStride(&chatter, 0.0, 1.0, 0.5, 0.2, 0.020, 0.0);
  EXPECT_EQ(bounce.monitor.Evaluate(bounce.events).unloaded_stances, 1);
  EXPECT_EQ(chatter.monitor.Evaluate(chatter.events).unloaded_stances, 0);
}

TEST(GaitMonitor, LoadOnTheOtherBeltFlagsTheStance) {
  Trial crossing, light;
  AddStride(&crossing, 0.0, 1.0, 0.5, -1.0, 0.0, 0.1 * kWeightN);
  AddStride(&light, 0.0, 1.0, 0.5, -1.0, 0.0, 0.02 * kWeightN);
  const GaitChecks c = crossing.monitor.Evaluate(crossing.events);
  EXPECT_EQ(c.crossing_stances, 1);
  ASSERT_EQ(c.stances.size(), 1u);
  EXPECT_TRUE(c.stances[0].crossed_lane);
  EXPECT_EQ(light.monitor.Evaluate(light.events).crossing_stances, 0);
}

// A vibration: M = 10 sin(2 pi 50 t) N·m against a rate of -3 sin(2 pi 50 t)
// rad/s gives P = 30 sin^2 = 15 (1 - cos(2 pi 100 t)) W, mean 15 W, over a
// 2 s stride whose 1 % (20 ms) holds two periods of P. A curve sampled once
// per percent reads P at the same phase, cos = 1, i.e. 0 W; the stride's
// power curve must read the 15 W mean, and its work 30 J, all of it
// positive.
TEST(GaitMonitor, AVibrationsNetPowerShowsInThePowerCurveAndItsWork) {
  GaitMonitor monitor(kWeightN, kDtS);
  std::vector<datasets::GaitEvent> events = {{0.0, datasets::Side::kLeft, datasets::EventKind::kFootStrike},
                                             {1.2, datasets::Side::kLeft, datasets::EventKind::kToeOff},
                                             {2.0, datasets::Side::kLeft, datasets::EventKind::kFootStrike}};
  for (int i = 0; i <= 2100; ++i) {
    const double t = i * kDtS;
    const double own[2] = {t < 1.2 ? kWeightN : 0.0, 0.0}, other[2] = {0.0, 0.0};
    const double wave = std::sin(2.0 * kPi * 50.0 * t);
    monitor.Add(t, own, other, 10.0 * wave, -3.0 * wave, 20.0, 1.0);
    monitor.AddJoints(JointSample{});
  }
  const GaitChecks c = monitor.Evaluate(events);
  ASSERT_EQ(c.strides.size(), 1u);
  EXPECT_NEAR(c.mean_positive_ankle_work_j, 30.0, 0.05);
  EXPECT_NEAR(c.mean_negative_ankle_work_j, 0.0, 1e-9);
  ASSERT_EQ(c.curves.ankle_power_w.size(), static_cast<size_t>(StrideCurves::kSamples));
  for (int j = 1; j + 1 < StrideCurves::kSamples; ++j) EXPECT_NEAR(c.curves.ankle_power_w[j], 15.0, 0.1) << j;
}

// The load share of a push-off: 50 W of ankle power for 0.2 s while the
// left foot carries 300 N and the right 100 N (share 0.75), then 50 W for
// 0.2 s at 100 N against 300 N (0.25): the work-weighted share is 0.5; the
// dorsiflexion before it (negative power) and the power in swing, with the
// foot off the belt, do not count.
TEST(GaitMonitor, PushOffLoadShareIsTheFootsLoadShareWeightedByPositivePower) {
  GaitMonitor monitor(kWeightN, kDtS);
  std::vector<datasets::GaitEvent> events = {{0.0, datasets::Side::kLeft, datasets::EventKind::kFootStrike},
                                             {1.0, datasets::Side::kLeft, datasets::EventKind::kToeOff},
                                             {1.5, datasets::Side::kLeft, datasets::EventKind::kFootStrike}};
  for (int i = 0; i <= 1600; ++i) {
    const double t = i * kDtS;
    double own[2] = {t < 1.0 ? kWeightN : 0.0, t > 0.5 ? 100.0 : 0.0};
    const double other[2] = {0.0, 0.0};
    double moment = 0.0, rate = 0.0;
    if (t >= 0.2 && t < 0.4) { moment = 20.0; rate = 0.5; }  // -10 W: absorption
    if (t >= 0.6 && t < 0.8) { moment = 50.0; rate = -1.0; own[0] = 300.0; own[1] = 100.0; }
    if (t >= 0.8 && t < 1.0) { moment = 50.0; rate = -1.0; own[0] = 100.0; own[1] = 300.0; }
    if (t >= 1.1 && t < 1.3) { moment = -5.0; rate = 1.0; }  // +5 W in swing
    monitor.Add(t, own, other, moment, rate, 20.0, 1.0);
  }
  const GaitChecks c = monitor.Evaluate(events);
  ASSERT_EQ(c.strides.size(), 1u);
  EXPECT_NEAR(c.mean_positive_ankle_work_j, 21.0, 0.1);
  EXPECT_NEAR(c.mean_push_off_load_share, 0.5, 0.01);
}

}  // namespace
}  // namespace ankletune::sim
