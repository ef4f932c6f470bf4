#include "datasets/example_session.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <random>

#include "datasets/units.h"

namespace ankletune::datasets {
namespace {

constexpr double kTwoPi = 2.0 * units::kPi;
constexpr double kStanceFraction = 0.6;
constexpr double kMarkerRateHz = 100.0;
constexpr double kProsthesisRateHz = 100.0;
constexpr double kCopRateHz = 65.0;
constexpr double kFootHalfWidth_m = 0.09;
constexpr double kFootLength_m = 0.2;
constexpr double kPelvisHeight_m = 0.95;

// Gait phase in [0, 1) of a foot whose strikes are at first_strike + k·T.
double Phase(double t, double first_strike_s, double stride_s) {
  const double p = std::fmod(t - first_strike_s, stride_s) / stride_s;
  return p < 0.0 ? p + 1.0 : p;
}

// Heel position in the treadmill frame: back with the belt in stance, a
// smooth return (and lift) in swing.
Vec3 Heel(double phase, double x_m, double stride_s, double speed) {
  const double step_m = speed * stride_s * kStanceFraction;
  Vec3 p;
  p.x = x_m;
  if (phase < kStanceFraction) {
    p.y = step_m / 2.0 - speed * phase * stride_s;
    p.z = 0.07;
  } else {
    const double s = (phase - kStanceFraction) / (1.0 - kStanceFraction);
    p.y = -step_m / 2.0 + step_m * 0.5 * (1.0 - std::cos(units::kPi * s));
    p.z = 0.07 + 0.05 * std::sin(units::kPi * s);
  }
  return p;
}

}  // namespace

Session MakeExampleSession(const ExampleSessionOptions& o) {
  Session s;
  SessionMeta& m = s.meta;
  m.subject = SubjectInfo{"EX1", 59.0, 0.9, Side::kLeft};
  m.controller.kind = ControllerKind::kTibia;
  m.terrain.k_left_n_per_m = units::KnPerMToNPerM(63.0);
  m.terrain.k_right_n_per_m = units::KnPerMToNPerM(63.0);
  m.speed_m_per_s = o.speed_m_per_s;
  m.prosthesis_rate_hz = kProsthesisRateHz;
  m.marker_rate_hz = kMarkerRateHz;
  m.cop_rate_hz = kCopRateHz;
  m.source = "synthetic";
  m.notes = "example session made by datasets/example_session.cpp";
  for (const char* role : kMarkerRoles) m.marker_map[role] = role;

  const double T = o.stride_time_s;
  const double left_strike = o.lead_in_s;
  const double right_strike = o.lead_in_s + T / 2.0;
  const double f = 1.0 / T;
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, units::MmToM(o.marker_noise_mm));

  // Markers.
  const size_t n = static_cast<size_t>(std::floor(o.duration_s * kMarkerRateHz)) + 1;
  std::vector<std::string> names(kMarkerRoles.begin(), kMarkerRoles.end());
  for (size_t i = 0; i < o.extra_markers; ++i) {
    names.push_back((i + 1 < 10 ? "M0" : "M") + std::to_string(i + 1));
  }
  s.markers.time_s.resize(n);
  s.markers.markers.resize(names.size());
  for (size_t k = 0; k < names.size(); ++k) {
    s.markers.markers[k].name = names[k];
    s.markers.markers[k].position_m.resize(n);
  }
  for (size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kMarkerRateHz;
    s.markers.time_s[i] = t;
    const double ml = 0.025 * std::sin(kTwoPi * f * (t - left_strike));
    const double ap = 0.01 * std::sin(2.0 * kTwoPi * f * t);
    const double vt = kPelvisHeight_m + 0.02 * std::cos(2.0 * kTwoPi * f * t);
    const Vec3 pelvis[4] = {{ml - 0.125, ap + 0.08, vt},
                            {ml + 0.125, ap + 0.08, vt},
                            {ml - 0.05, ap - 0.1, vt + 0.02},
                            {ml + 0.05, ap - 0.1, vt + 0.02}};
    const Vec3 lhee = Heel(Phase(t, left_strike, T), -kFootHalfWidth_m, T, o.speed_m_per_s);
    const Vec3 rhee = Heel(Phase(t, right_strike, T), kFootHalfWidth_m, T, o.speed_m_per_s);
    const Vec3 ltoe{lhee.x, lhee.y + kFootLength_m, lhee.z - 0.04};
    const Vec3 rtoe{rhee.x, rhee.y + kFootLength_m, rhee.z - 0.04};
    const Vec3 clean[8] = {pelvis[0], pelvis[1], pelvis[2], pelvis[3], lhee, rhee, ltoe, rtoe};
    for (size_t k = 0; k < names.size(); ++k) {
      // Extra markers ride on the pelvis (a cluster), offset upwards.
      Vec3 p = k < 8 ? clean[k] : Vec3{pelvis[k % 4].x, pelvis[k % 4].y,
                                       pelvis[k % 4].z + 0.01 * static_cast<double>(k)};
      p.x += noise(rng);
      p.y += noise(rng);
      p.z += noise(rng);
      s.markers.markers[k].position_m[i] = p;
    }
  }
  if (o.with_gaps) {
    auto& lhee = s.markers.markers[4].position_m;
    auto& rtoe = s.markers.markers[7].position_m;
    for (size_t i = kExampleShortGapStart;
         i < kExampleShortGapStart + kExampleShortGapFrames && i < n; ++i) {
      lhee[i] = Vec3{};
    }
    for (size_t i = kExampleLongGapStart; i < kExampleLongGapStart + kExampleLongGapFrames && i < n;
         ++i) {
      rtoe[i] = Vec3{};
    }
  }

  // Prosthesis (left): stance moment and a tibia rotating at the stride rate.
  const size_t np = static_cast<size_t>(std::floor(o.duration_s * kProsthesisRateHz)) + 1;
  ProsthesisLog& p = s.prosthesis;
  for (size_t i = 0; i < np; ++i) {
    const double t = static_cast<double>(i) / kProsthesisRateHz;
    const double ph = Phase(t, left_strike, T);
    const double angle_deg = 6.0 * std::sin(kTwoPi * ph) - 7.0 * std::sin(2.0 * kTwoPi * ph);
    const double stance = ph < kStanceFraction ? std::sin(units::kPi * ph / kStanceFraction) : 0.0;
    const double moment_nm = 1.3 * m.subject.mass_kg * stance * stance;
    p.time_s.push_back(t);
    p.ankle_angle_rad.push_back(units::DegToRad(angle_deg));
    p.ankle_moment_nm.push_back(moment_nm);
    p.motor_position_m.push_back(units::MmToM(20.0 + 0.15 * moment_nm + 0.5 * angle_deg));
    p.tibia_gyro_rad_per_s.push_back(units::DegToRad(30.0 * kTwoPi * f * std::cos(kTwoPi * ph)));
  }

  // Force mat: CoP from heel to toe in stance, NaN when unloaded.
  const size_t nc = static_cast<size_t>(std::floor(o.duration_s * kCopRateHz)) + 1;
  const double weight_n = m.subject.mass_kg * units::kGravity_m_per_s2;
  const auto foot = [&](double t, double strike, double x_m, FootCop* fc) {
    const double ph = Phase(t, strike, T);
    if (ph >= kStanceFraction) {
      fc->cop_ml_m.push_back(kNaN);
      fc->cop_ap_m.push_back(kNaN);
      fc->force_vt_n.push_back(0.0);
      return;
    }
    const double sp = ph / kStanceFraction;
    const Vec3 heel = Heel(ph, x_m, T, o.speed_m_per_s);
    fc->cop_ml_m.push_back(x_m);
    fc->cop_ap_m.push_back(heel.y + kFootLength_m * sp);
    // Double hump: loading response and push-off.
    fc->force_vt_n.push_back(weight_n * (std::sin(units::kPi * sp) +
                                         0.15 * std::sin(3.0 * units::kPi * sp)));
  };
  for (size_t i = 0; i < nc; ++i) {
    const double t = static_cast<double>(i) / kCopRateHz;
    s.cop.time_s.push_back(t);
    foot(t, left_strike, -kFootHalfWidth_m, &s.cop.left);
    foot(t, right_strike, kFootHalfWidth_m, &s.cop.right);
  }

  // Events inside the recording.
  for (int side = 0; side < 2; ++side) {
    const double first = side == 0 ? left_strike : right_strike;
    for (double ts = first; ts <= o.duration_s; ts += T) {
      s.recorded_events.push_back({ts, side == 0 ? Side::kLeft : Side::kRight,
                                   EventKind::kFootStrike});
      const double to = ts + kStanceFraction * T;
      if (to <= o.duration_s) {
        s.recorded_events.push_back({to, side == 0 ? Side::kLeft : Side::kRight,
                                     EventKind::kToeOff});
      }
    }
  }
  std::sort(s.recorded_events.begin(), s.recorded_events.end(),
            [](const GaitEvent& a, const GaitEvent& b) { return a.time_s < b.time_s; });
  return s;
}

}  // namespace ankletune::datasets
