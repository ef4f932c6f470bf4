#include "datasets/gap_fill.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "datasets/session.h"

namespace ankletune::datasets {
namespace {

constexpr double kTolerance = 1e-9;

// A cubic in time: what cubic interpolation must reproduce exactly.
double Cubic(double t) { return 0.3 - 1.2 * t + 0.8 * t * t - 0.25 * t * t * t; }

std::vector<double> Times(size_t n, double rate_hz) {
  std::vector<double> t(n);
  for (size_t i = 0; i < n; ++i) t[i] = static_cast<double>(i) / rate_hz;
  return t;
}

MarkerSet OneMarker(size_t n) {
  MarkerSet set;
  set.time_s = Times(n, 100.0);
  MarkerTrajectory m;
  m.name = "RHEE";
  for (const double t : set.time_s) m.position_m.push_back(Vec3{Cubic(t), 2.0 * Cubic(t), -t});
  set.markers.push_back(m);
  return set;
}

TEST(GapFillTest, ReproducesACubicExactly) {
  MarkerSet set = OneMarker(100);
  for (size_t i = 40; i < 48; ++i) set.markers[0].position_m[i] = Vec3{};
  const GapReport r = FillMarkerGaps(&set);
  ASSERT_EQ(r.filled.size(), 1u);
  EXPECT_TRUE(r.left.empty());
  EXPECT_EQ(r.filled[0].marker, "RHEE");
  EXPECT_EQ(r.filled[0].start_frame, 40u);
  EXPECT_EQ(r.filled[0].length_frames, 8u);
  EXPECT_NEAR(r.filled[0].start_time_s, 0.40, kTolerance);
  for (size_t i = 40; i < 48; ++i) {
    const double t = set.time_s[i];
    EXPECT_NEAR(set.markers[0].position_m[i].x, Cubic(t), kTolerance);
    EXPECT_NEAR(set.markers[0].position_m[i].y, 2.0 * Cubic(t), kTolerance);
    EXPECT_NEAR(set.markers[0].position_m[i].z, -t, kTolerance);
  }
}

TEST(GapFillTest, OneMissingComponentMakesTheWholeFrameMissing) {
  MarkerSet set = OneMarker(50);
  set.markers[0].position_m[20].y = kNaN;
  const GapReport r = FillMarkerGaps(&set);
  ASSERT_EQ(r.filled.size(), 1u);
  EXPECT_NEAR(set.markers[0].position_m[20].y, 2.0 * Cubic(0.2), kTolerance);
  EXPECT_NEAR(set.markers[0].position_m[20].x, Cubic(0.2), kTolerance);
}

TEST(GapFillTest, LongAndEdgeGapsStayNaNAndAreReported) {
  MarkerSet set = OneMarker(200);
  auto& p = set.markers[0].position_m;
  for (size_t i = 0; i < 3; ++i) p[i] = Vec3{};       // at the start: no sample before
  for (size_t i = 50; i < 61; ++i) p[i] = Vec3{};     // 11 frames > default 10
  for (size_t i = 100; i < 110; ++i) p[i] = Vec3{};   // exactly 10: filled
  for (size_t i = 197; i < 200; ++i) p[i] = Vec3{};   // at the end
  const GapReport r = FillMarkerGaps(&set);
  ASSERT_EQ(r.left.size(), 3u);
  EXPECT_EQ(r.left[0].start_frame, 0u);
  EXPECT_EQ(r.left[1].start_frame, 50u);
  EXPECT_EQ(r.left[1].length_frames, 11u);
  EXPECT_NEAR(r.left[1].start_time_s, 0.5, kTolerance);
  EXPECT_EQ(r.left[2].start_frame, 197u);
  ASSERT_EQ(r.filled.size(), 1u);
  EXPECT_EQ(r.filled[0].start_frame, 100u);
  EXPECT_EQ(r.frames_left(), 17u);
  EXPECT_EQ(r.frames_filled(), 10u);
  for (size_t i = 50; i < 61; ++i) EXPECT_TRUE(std::isnan(p[i].x)) << i;  // never zero-filled
  EXPECT_TRUE(std::isnan(p[0].x));
  EXPECT_TRUE(std::isnan(p[199].z));

  MarkerSet set2 = OneMarker(200);
  for (size_t i = 50; i < 61; ++i) set2.markers[0].position_m[i] = Vec3{};
  GapFillOptions longer;
  longer.max_gap_frames = 11;
  EXPECT_EQ(FillMarkerGaps(&set2, longer).filled.size(), 1u);
}

TEST(GapFillTest, NonUniformTimeAndNeighbouringGaps) {
  // Time steps that vary; a second gap two frames after the first, so the
  // first gap's right-hand support skips over it.
  std::vector<double> t;
  for (int i = 0; i < 40; ++i) t.push_back(0.01 * i + 0.002 * std::sin(1.3 * i));
  std::vector<double> v;
  for (const double x : t) v.push_back(Cubic(x));
  for (int i : {10, 11, 12, 14, 15}) v[static_cast<size_t>(i)] = kNaN;
  const GapReport r = FillGaps(t, &v, "c");
  ASSERT_EQ(r.filled.size(), 2u);
  for (int i : {10, 11, 12, 14, 15}) {
    EXPECT_NEAR(v[static_cast<size_t>(i)], Cubic(t[static_cast<size_t>(i)]), kTolerance) << i;
  }
}

TEST(GapFillTest, AgreesWithNumpyCubicThroughTheSameFourSamples) {
  // Independent reference: numpy.polyfit of degree 3 through the two
  // samples either side of the gap, evaluated inside it.
  const char* python = "/usr/bin/python3";
  if (std::system((std::string(python) + " -c 'import numpy' 2>/dev/null").c_str()) != 0) {
    GTEST_SKIP() << "Debian python3 with numpy not available";
  }
  std::vector<double> t = Times(60, 100.0);
  std::vector<double> v;
  for (const double x : t) v.push_back(std::sin(7.0 * x) + 0.3 * std::cos(23.0 * x));
  const std::vector<double> orig = v;
  for (size_t i = 30; i < 36; ++i) v[i] = kNaN;
  FillGaps(t, &v, "s");
  std::string cmd = std::string(python) +
                    " -c 'import numpy as np; t=np.arange(60)/100.0; "
                    "y=np.sin(7*t)+0.3*np.cos(23*t); k=[28,29,36,37]; "
                    "p=np.polyfit(t[k],y[k],3); print(\" \".join(\"%.17g\"%x for x in "
                    "np.polyval(p,t[30:36])))'";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buf[1024] = {0};
  const size_t got = fread(buf, 1, sizeof(buf) - 1, pipe);
  pclose(pipe);
  ASSERT_GT(got, 0u);
  char* p = buf;
  constexpr double kNumpyTolerance = 1e-9;
  for (size_t i = 30; i < 36; ++i) {
    const double ref = std::strtod(p, &p);
    EXPECT_NEAR(v[i], ref, kNumpyTolerance) << i;
  }
  // And it is an interpolation, not a copy of the truth.
  EXPECT_GT(std::abs(v[33] - orig[33]), 1e-6);
}

TEST(GapFillTest, FindGapsListsRunsInOrder) {
  MarkerSet set = OneMarker(30);
  set.markers[0].position_m[3] = Vec3{};
  set.markers[0].position_m[4] = Vec3{};
  set.markers[0].position_m[29] = Vec3{};
  const auto gaps = FindGaps(set.markers[0], set.time_s);
  ASSERT_EQ(gaps.size(), 2u);
  EXPECT_EQ(gaps[0].start_frame, 3u);
  EXPECT_EQ(gaps[0].length_frames, 2u);
  EXPECT_EQ(gaps[1].start_frame, 29u);
  EXPECT_THROW(FindGaps(set.markers[0], Times(10, 100.0)), std::invalid_argument);
}

}  // namespace
}  // namespace ankletune::datasets
