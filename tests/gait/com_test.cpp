// CoM, velocity, XcoM and pendulum length against closed forms.
#include "gait/com.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "datasets/input_error.h"

namespace ankletune::gait {
namespace {

constexpr double kTolerance = 1e-12;

datasets::MarkerTrajectory Marker(const std::string& name, const std::vector<double>& t,
                                  double x0, double y0, double z0, double vy) {
  datasets::MarkerTrajectory m;
  m.name = name;
  for (double ti : t) m.position_m.push_back({x0 + 0.02 * std::sin(2 * M_PI * ti), y0 + vy * ti, z0});
  return m;
}

TEST(Com, MeanOfPelvisMarkersAndForwardDifference) {
  std::vector<double> t;
  for (int i = 0; i < 200; ++i) t.push_back(0.01 * i);
  const auto a = Marker("LASI", t, -0.12, 0.10, 0.95, 0.5);
  const auto b = Marker("RASI", t, 0.12, 0.10, 0.95, 0.5);
  const auto c = Marker("LPSI", t, -0.05, -0.08, 0.97, 0.5);
  const auto d = Marker("RPSI", t, 0.05, -0.08, 0.97, 0.5);
  const ComTrack com = ComFromPelvis(t, {&a, &b, &c, &d}, 0.01);
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_NEAR(com.position_m[0][i], 0.02 * std::sin(2 * M_PI * t[i]), kTolerance);
    EXPECT_NEAR(com.position_m[1][i], 0.01 + 0.5 * t[i], kTolerance);
    EXPECT_NEAR(com.position_m[2][i], 0.96, kTolerance);
  }
  // Forward difference of a line is its slope exactly (up to rounding).
  for (size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(com.velocity_m_per_s[1][i], 0.5, 1e-9);
  const double expected_vx = 0.02 * (std::sin(2 * M_PI * t[11]) - std::sin(2 * M_PI * t[10])) / 0.01;
  EXPECT_NEAR(com.velocity_m_per_s[0][10], expected_vx, 1e-9);
}

TEST(Com, MissingMarkerSampleIsNaN) {
  std::vector<double> t = {0.0, 0.01, 0.02};
  auto a = Marker("LASI", t, 0, 0, 1, 0);
  const auto b = Marker("RASI", t, 0, 0, 1, 0), c = Marker("LPSI", t, 0, 0, 1, 0),
             d = Marker("RPSI", t, 0, 0, 1, 0);
  a.position_m[1].x = datasets::kNaN;
  const ComTrack com = ComFromPelvis(t, {&a, &b, &c, &d}, 0.01);
  EXPECT_TRUE(std::isnan(com.position_m[0][1]));
  EXPECT_FALSE(std::isnan(com.position_m[1][1]));
}

TEST(Com, PelvisMarkersNamesTheMissingRole) {
  try {
    PelvisMarkers([](const char* role) -> const datasets::MarkerTrajectory* {
      static datasets::MarkerTrajectory m;
      return std::string(role) == "LPSI" ? nullptr : &m;
    });
    FAIL() << "no error";
  } catch (const datasets::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("LPSI"), std::string::npos);
  }
}

TEST(Com, ExtrapolatedComAndPendulumLength) {
  // XcoM = p + v·√(l/g): l = 0.981 m gives √0.1 s.
  const std::vector<double> x = ExtrapolatedCom({0.1, 0.2}, {1.0, -2.0}, 0.981);
  EXPECT_NEAR(x[0], 0.1 + std::sqrt(0.1), kTolerance);
  EXPECT_NEAR(x[1], 0.2 - 2.0 * std::sqrt(0.1), kTolerance);
  EXPECT_THROW(ExtrapolatedCom({0.0}, {0.0}, 0.0), datasets::InputError);

  // CoM at (0, 0, 0.96), heel moving so that at the strikes the distance is
  // a 3-4-5 triangle scaled to 0.5 m and 1.0 m: mean 0.75 m.
  ComTrack com;
  for (int i = 0; i <= 100; ++i) {
    com.time_s.push_back(0.01 * i);
    com.position_m[0].push_back(0.0);
    com.position_m[1].push_back(0.0);
    com.position_m[2].push_back(0.96);
  }
  datasets::MarkerTrajectory heel;
  heel.name = "LHEE";
  for (int i = 0; i <= 100; ++i) {
    const double s = i <= 50 ? 0.1 : 0.2;  // 0.3-0.4 → 0.5 m, 0.6-0.8 → 1.0 m
    heel.position_m.push_back({0.0, 3 * s, 0.96 - 4 * s});
  }
  const PendulumLength l = PendulumLengthAtStrikes(com, heel, {0.2, 0.8, 5.0});
  EXPECT_EQ(l.n_strikes, 2u);  // 5.0 s lies outside the recording
  EXPECT_NEAR(l.l_m, 0.75, kTolerance);
}

}  // namespace
}  // namespace ankletune::gait
