// The kinematic session generator: its numbers are the ones it promises
// (rates, stride time, pelvis width, sway frequencies, the moment-angle
// relation, gaps) and it is deterministic for a seed.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "datasets/input_error.h"
#include "datasets/synth/session_generator.h"
#include "datasets/units.h"

namespace ankletune::datasets::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Amplitude of x at frequency f_hz (single-bin DFT), samples at rate_hz.
double Amplitude(const std::vector<double>& x, double f_hz, double rate_hz) {
  std::complex<double> s = 0.0;
  double mean = 0.0;
  for (double v : x) mean += v;
  mean /= static_cast<double>(x.size());
  for (size_t k = 0; k < x.size(); ++k) {
    s += (x[k] - mean) * std::polar(1.0, -2.0 * kPi * f_hz * static_cast<double>(k) / rate_hz);
  }
  return 2.0 * std::abs(s) / static_cast<double>(x.size());
}

TEST(SynthSession, GaitNumbersAreRealistic) {
  SessionGeneratorOptions o;
  o.strides = 60;
  o.seed = 9;
  const GeneratedSession g = GenerateSession(o);
  const Session& s = g.session;
  // 60 strides + lead-in and tail.
  ASSERT_GE(g.truth.foot_strike_s[0].size(), 61u);
  double mean_stride = 0.0;
  const auto& fs = g.truth.foot_strike_s[0];
  for (size_t i = 0; i + 1 < fs.size(); ++i) mean_stride += fs[i + 1] - fs[i];
  mean_stride /= static_cast<double>(fs.size() - 1);
  EXPECT_NEAR(mean_stride, 1.47, 0.02);
  // Stance ~60 %.
  EXPECT_NEAR((g.truth.toe_off_s[0][1] - fs[0]) / (fs[1] - fs[0]), 0.6, 0.03);
  // Rates.
  EXPECT_NEAR(s.prosthesis.time_s[1] - s.prosthesis.time_s[0], 0.01, 1e-12);
  EXPECT_NEAR(s.cop.time_s[1] - s.cop.time_s[0], 1.0 / 65.0, 1e-12);
  // Pelvis width between ASIS markers.
  const MarkerTrajectory* lasi = s.markers.Find("LASI");
  const MarkerTrajectory* rasi = s.markers.Find("RASI");
  ASSERT_TRUE(lasi && rasi);
  EXPECT_NEAR(rasi->position_m[100].x - lasi->position_m[100].x, 0.25, 0.005);
  // CoM sway: ML at the stride frequency, VT at twice it.
  std::vector<double> ml, vt;
  const size_t n = static_cast<size_t>(50 * 1.47 * 100);
  for (size_t k = 100; k < 100 + n; ++k) {
    ml.push_back(0.5 * (lasi->position_m[k].x + rasi->position_m[k].x));
    vt.push_back(0.5 * (lasi->position_m[k].z + rasi->position_m[k].z));
  }
  const double f = 1.0 / mean_stride;
  EXPECT_GT(Amplitude(ml, f, 100.0), 0.015);
  EXPECT_LT(Amplitude(ml, 2 * f, 100.0), 0.003);
  EXPECT_GT(Amplitude(vt, 2 * f, 100.0), 0.012);
  EXPECT_LT(Amplitude(vt, f, 100.0), 0.003);
}

TEST(SynthSession, MomentFollowsTheKnownRelationInStance) {
  SessionGeneratorOptions o;
  o.strides = 10;
  o.angle_noise_rad = 0.0;
  o.moment_noise_nm = 0.0;
  const GeneratedSession g = GenerateSession(o);
  const ProsthesisLog& log = g.session.prosthesis;
  const auto& fs = g.truth.foot_strike_s[0];
  const auto& to = g.truth.toe_off_s[0];
  size_t checked = 0;
  for (size_t k = 0; k < log.size(); ++k) {
    const double t = log.time_s[k];
    for (size_t i = 0; i + 1 < fs.size(); ++i) {
      if (t < fs[i] || t >= fs[i + 1]) continue;
      double toe_off = 0.0;
      for (double v : to)
        if (v > fs[i]) { toe_off = v; break; }
      const double s = (t - fs[i]) / (toe_off - fs[i]);
      if (s > 0.05 && s < 0.9) {
        EXPECT_NEAR(log.ankle_moment_nm[k],
                    o.quasi_stiffness_nm_per_rad * (log.ankle_angle_rad[k] - o.moment_reference_angle_rad),
                    1e-9);
        ++checked;
      }
      if (t > toe_off + 0.01) {
        EXPECT_EQ(log.ankle_moment_nm[k], 0.0);
      }
    }
  }
  EXPECT_GT(checked, 500u);
}

TEST(SynthSession, SeededAndGapsAreNaN) {
  SessionGeneratorOptions o;
  o.strides = 8;
  o.marker_gaps = 2;
  const GeneratedSession a = GenerateSession(o), b = GenerateSession(o);
  EXPECT_EQ(a.session.prosthesis.ankle_moment_nm, b.session.prosthesis.ankle_moment_nm);
  ASSERT_EQ(a.truth.gap_intervals_s.size(), 2u);
  const MarkerTrajectory* heel = a.session.markers.Find("LHEE");
  size_t nan = 0;
  for (const Vec3& p : heel->position_m) nan += std::isnan(p.x);
  EXPECT_EQ(nan, 2u * 30u);
  o.seed = 2;
  EXPECT_NE(GenerateSession(o).session.prosthesis.ankle_moment_nm,
            a.session.prosthesis.ankle_moment_nm);
  o.stride_time_s = -1.0;
  EXPECT_THROW(GenerateSession(o), InputError);
}

}  // namespace
}  // namespace ankletune::datasets::synth
