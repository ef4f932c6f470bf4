// Kinematic session generator (see session_generator.h for the model).
#include "datasets/synth/session_generator.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "datasets/input_error.h"
#include "datasets/units.h"

namespace ankletune::datasets::synth {
namespace {

constexpr double kPi = units::kPi;

// Cosine interpolation between knots (u, value): zero slope at every knot,
// so joint profiles are smooth and peak exactly at their knots.
double CosineKnots(const std::vector<std::pair<double, double>>& knots, double u) {
  if (u <= knots.front().first) return knots.front().second;
  for (size_t k = 0; k + 1 < knots.size(); ++k) {
    const auto& [u0, v0] = knots[k];
    const auto& [u1, v1] = knots[k + 1];
    if (u <= u1) {
      const double f = (u - u0) / (u1 - u0);
      return v0 + (v1 - v0) * 0.5 * (1.0 - std::cos(kPi * f));
    }
  }
  return knots.back().second;
}

// Cubic Hermite on [0, 1] with end values p0, p1 and end slopes m0, m1.
double Hermite(double p0, double m0, double p1, double m1, double w) {
  const double w2 = w * w, w3 = w2 * w;
  return (2 * w3 - 3 * w2 + 1) * p0 + (w3 - 2 * w2 + w) * m0 + (-2 * w3 + 3 * w2) * p1 +
         (w3 - w2) * m1;
}

struct StrideParams {
  double strike_s = 0.0;      // foot strike starting the stride
  double duration_s = 0.0;
  double stance_s = 0.0;      // foot strike to toe-off
  double angle_scale = 1.0;
  double angle_offset_rad = 0.0;
  double k_nm_per_rad = 0.0;
};

// Where one foot is in its cycle at time t.
struct FootPhase {
  const StrideParams* stride = nullptr;
  const StrideParams* next = nullptr;
  double tau_s = 0.0;          // time since the stride's foot strike
  bool stance = false;
  double progress = 0.0;       // stance progress s or swing progress w, 0..1
};

class Foot {
 public:
  explicit Foot(std::vector<StrideParams> strides) : strides_(std::move(strides)) {}
  const std::vector<StrideParams>& strides() const { return strides_; }

  FootPhase At(double t) const {
    // strides_ covers the whole recording with a margin on both sides.
    auto it = std::upper_bound(strides_.begin(), strides_.end(), t,
                               [](double v, const StrideParams& s) { return v < s.strike_s; });
    const size_t i = it == strides_.begin() ? 0 : static_cast<size_t>(it - strides_.begin()) - 1;
    FootPhase p;
    p.stride = &strides_[i];
    p.next = &strides_[std::min(i + 1, strides_.size() - 1)];
    p.tau_s = t - p.stride->strike_s;
    p.stance = p.tau_s < p.stride->stance_s;
    p.progress = p.stance ? p.tau_s / p.stride->stance_s
                          : (p.tau_s - p.stride->stance_s) /
                                (p.stride->duration_s - p.stride->stance_s);
    p.progress = std::clamp(p.progress, 0.0, 1.0);
    return p;
  }

  // Continuous stride count: i + tau/T (drives the CoM oscillation).
  double CyclePhase(double t) const {
    const FootPhase p = At(t);
    return static_cast<double>(p.stride - strides_.data()) + p.tau_s / p.stride->duration_s;
  }

 private:
  std::vector<StrideParams> strides_;
};

// Prosthetic ankle angle (rad), dorsiflexion positive.
double AnkleAngle(const FootPhase& p) {
  const double deg = units::kRadPerDeg;
  const double a = p.stride->angle_scale, o = p.stride->angle_offset_rad;
  if (p.stance) {
    return CosineKnots({{0.0, o}, {0.1, o - 4 * deg * a}, {0.85, o + 6 * deg * a},
                        {1.0, o - 12 * deg * a}},
                       p.progress);
  }
  return CosineKnots({{0.0, o - 12 * deg * a}, {0.5, o + 2 * deg * a},
                      {1.0, p.next->angle_offset_rad}},
                     p.progress);
}

// Stance moment: the known relation K·(q - q_ref) from 3 % to 95 % of
// stance, faded in linearly from zero at foot strike and, after 95 %, run
// down linearly in time to zero at toe-off (so onset and offset are sharp).
double AnkleMoment(const FootPhase& p, double q_ref_rad) {
  if (!p.stance) return 0.0;
  const double k = p.stride->k_nm_per_rad;
  const double s = p.progress;
  if (s <= 0.95) return k * (AnkleAngle(p) - q_ref_rad) * std::min(1.0, s / 0.03);
  FootPhase at95 = p;
  at95.progress = 0.95;
  return k * (AnkleAngle(at95) - q_ref_rad) * (1.0 - s) / 0.05;
}

// Vertical force shape of one foot in stance, in body weights.
double ForceShape(double s) {
  if (s < 0.12) return 1.1 * s / 0.12;
  if (s > 0.88) return 1.1 * (1.0 - s) / 0.12;
  if (s < 0.5) return 1.1 - 0.3 * 0.5 * (1.0 - std::cos(kPi * (s - 0.12) / 0.38));
  return 0.8 + 0.3 * 0.5 * (1.0 - std::cos(kPi * (s - 0.5) / 0.38));
}

void Require(bool ok, const std::string& what) {
  if (!ok) throw InputError("session generator: " + what);
}

}  // namespace

bool SessionGeneratorOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  if (strides < 1) m << "strides = " << strides << ", expected >= 1";
  else if (!(stride_time_s > 0.3 && stride_time_s < 5.0))
    m << "stride_time_s = " << stride_time_s << ", expected in (0.3, 5)";
  else if (!(stride_time_cv >= 0.0 && stride_time_cv < 0.2))
    m << "stride_time_cv = " << stride_time_cv << ", expected in [0, 0.2)";
  else if (!(stance_fraction > 0.3 && stance_fraction < 0.8))
    m << "stance_fraction = " << stance_fraction << ", expected in (0.3, 0.8)";
  else if (!(stance_fraction_sd >= 0.0 && stance_fraction_sd < 0.05))
    m << "stance_fraction_sd = " << stance_fraction_sd << ", expected in [0, 0.05)";
  else if (!(speed_m_per_s > 0.0)) m << "speed_m_per_s = " << speed_m_per_s << ", expected > 0";
  else if (!(prosthesis_rate_hz > 0 && marker_rate_hz > 0 && cop_rate_hz > 0))
    m << "sampling rates must be > 0";
  else if (!(quasi_stiffness_nm_per_rad > 0.0))
    m << "quasi_stiffness_nm_per_rad = " << quasi_stiffness_nm_per_rad << ", expected > 0";
  else if (!(stiffness_cv >= 0.0 && stiffness_cv < 0.3))
    m << "stiffness_cv = " << stiffness_cv << ", expected in [0, 0.3)";
  else if (!(lead_in_s >= 0.0)) m << "lead_in_s = " << lead_in_s << ", expected >= 0";
  else if (!(marker_gap_s > 0.0)) m << "marker_gap_s = " << marker_gap_s << ", expected > 0";
  else if (marker_noise_m < 0 || angle_noise_rad < 0 || moment_noise_nm < 0 ||
           force_noise_n < 0 || cop_noise_m < 0)
    m << "noise levels must be >= 0";
  if (m.str().empty()) return true;
  if (error) *error = m.str();
  return false;
}

GeneratedSession GenerateSession(const SessionGeneratorOptions& o) {
  std::string why;
  Require(o.IsValid(&why), why);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto noise = [&](double sd) { return sd > 0.0 ? sd * gauss(rng) : 0.0; };

  // Left strides from index -2 (before the recording) to strides + 2, so
  // both feet are defined over the whole recording.
  const int first = -2;
  const int last = static_cast<int>(o.strides) + 2;
  auto make_stride = [&](double strike_s) {
    StrideParams s;
    s.strike_s = strike_s;
    s.duration_s = o.stride_time_s * (1.0 + o.stride_time_cv * std::clamp(gauss(rng), -3.0, 3.0));
    s.stance_s = s.duration_s *
                 (o.stance_fraction + o.stance_fraction_sd * std::clamp(gauss(rng), -3.0, 3.0));
    s.angle_scale = 1.0 + o.angle_amplitude_cv * std::clamp(gauss(rng), -3.0, 3.0);
    s.angle_offset_rad = o.angle_offset_sd_rad * std::clamp(gauss(rng), -3.0, 3.0);
    s.k_nm_per_rad =
        o.quasi_stiffness_nm_per_rad * (1.0 + o.stiffness_cv * std::clamp(gauss(rng), -3.0, 3.0));
    return s;
  };
  std::vector<StrideParams> left;
  double t = o.lead_in_s - 2.0 * o.stride_time_s;
  for (int i = first; i <= last; ++i) {
    left.push_back(make_stride(t));
    t += left.back().duration_s;
  }
  // The right foot strikes half-way through each left stride.
  std::vector<StrideParams> right;
  for (size_t i = 0; i + 1 < left.size(); ++i) {
    const double strike = left[i].strike_s + 0.5 * left[i].duration_s;
    const double next = left[i + 1].strike_s + 0.5 * left[i + 1].duration_s;
    StrideParams s = make_stride(strike);
    s.stance_s *= (next - strike) / s.duration_s;
    s.duration_s = next - strike;
    right.push_back(s);
  }
  // Re-time left strides to end exactly where the next begins.
  for (size_t i = 0; i + 1 < left.size(); ++i) {
    left[i].duration_s = left[i + 1].strike_s - left[i].strike_s;
  }
  const Foot feet[2] = {Foot(left), Foot(right)};
  const size_t first_recorded = static_cast<size_t>(-first);  // left[2] at lead_in_s
  const double t_end = left[first_recorded + o.strides].strike_s + 0.5;

  GeneratedSession g;
  Session& s = g.session;
  s.meta.subject.mass_kg = o.body_mass_kg;
  s.meta.subject.prosthetic_side = o.prosthetic_side;
  s.meta.controller.kind = o.controller;
  s.meta.controller.k_d_nm_per_rad = o.k_d_nm_per_rad;
  s.meta.speed_m_per_s = o.speed_m_per_s;
  s.meta.prosthesis_rate_hz = o.prosthesis_rate_hz;
  s.meta.marker_rate_hz = o.marker_rate_hz;
  s.meta.cop_rate_hz = o.cop_rate_hz;
  s.meta.source = "synthetic";
  {
    std::ostringstream n;
    n << "session_generator seed " << o.seed << ", " << o.strides << " strides, K = "
      << units::NmPerRadToNmPerDeg(o.quasi_stiffness_nm_per_rad) << " N·m/deg";
    s.meta.notes = n.str();
  }

  // Truth events inside the recording.
  for (int side = 0; side < 2; ++side) {
    for (const StrideParams& st : feet[side].strides()) {
      if (st.strike_s >= 0.0 && st.strike_s <= t_end) g.truth.foot_strike_s[side].push_back(st.strike_s);
      const double to = st.strike_s + st.stance_s;
      if (to >= 0.0 && to <= t_end) g.truth.toe_off_s[side].push_back(to);
    }
  }
  {
    // The prosthetic side's own strides carry the K that matters.
    const auto& ps = feet[static_cast<int>(o.prosthetic_side)].strides();
    double k_sum = 0.0;
    size_t n = 0;
    for (const StrideParams& st : ps) {
      if (st.strike_s >= 0.0 && st.strike_s + st.duration_s <= t_end) {
        k_sum += st.k_nm_per_rad;
        ++n;
      }
    }
    g.truth.quasi_stiffness_nm_per_rad = n > 0 ? k_sum / static_cast<double>(n) : 0.0;
  }

  // Markers.
  const double v = o.speed_m_per_s;
  auto com = [&](double time_s) {
    const double phi = feet[0].CyclePhase(time_s);
    Vec3 c;
    c.x = -o.ml_sway_m * std::sin(2.0 * kPi * phi);
    c.y = o.ap_sway_m * std::cos(4.0 * kPi * phi);
    c.z = o.pelvis_height_m - o.vt_sway_m * std::cos(4.0 * kPi * (phi - 0.05));
    return c;
  };
  // Heel AP position (lab frame, treadmill belt moving backwards at v).
  auto heel = [&](int side, double time_s) {
    const FootPhase p = feet[side].At(time_s);
    const double half = 0.5 * v * p.stride->stance_s;
    Vec3 h;
    h.x = (side == 0 ? -0.5 : 0.5) * o.step_width_m;
    if (p.stance) {
      h.y = half + 0.02 - v * p.tau_s;
      h.z = 0.05;
    } else {
      const double swing_s = p.stride->duration_s - p.stride->stance_s;
      const double y0 = -half + 0.02;
      const double y1 = 0.5 * v * p.next->stance_s + 0.02;
      // Leaves and lands moving forward at belt speed relative to the lab
      // (symmetric corners at toe-off and foot strike).
      h.y = Hermite(y0, v * swing_s, y1, v * swing_s, p.progress);
      h.z = 0.05 + 0.08 * std::sin(kPi * p.progress);
    }
    return h;
  };
  const double rate_m = o.marker_rate_hz;
  const auto n_markers = static_cast<size_t>(std::floor(t_end * rate_m)) + 1;
  s.markers.time_s.resize(n_markers);
  const char* names[8] = {"LASI", "RASI", "LPSI", "RPSI", "LHEE", "RHEE", "LTOE", "RTOE"};
  for (const char* n : names) s.markers.markers.push_back({n, std::vector<Vec3>(n_markers)});
  const double hw = 0.5 * o.pelvis_width_m;
  const Vec3 pelvis_offsets[4] = {{-hw, 0.12, 0.0}, {hw, 0.12, 0.0}, {-0.05, -0.08, 0.02},
                                  {0.05, -0.08, 0.02}};
  for (size_t k = 0; k < n_markers; ++k) {
    const double tk = static_cast<double>(k) / rate_m;
    s.markers.time_s[k] = tk;
    const Vec3 c = com(tk);
    for (int m = 0; m < 4; ++m) {
      s.markers.markers[m].position_m[k] = {c.x + pelvis_offsets[m].x + noise(o.marker_noise_m),
                                            c.y + pelvis_offsets[m].y + noise(o.marker_noise_m),
                                            c.z + pelvis_offsets[m].z + noise(o.marker_noise_m)};
    }
    for (int side = 0; side < 2; ++side) {
      const Vec3 h = heel(side, tk);
      s.markers.markers[4 + side].position_m[k] = {h.x + noise(o.marker_noise_m),
                                                   h.y + noise(o.marker_noise_m),
                                                   h.z + noise(o.marker_noise_m)};
      s.markers.markers[6 + side].position_m[k] = {h.x + noise(o.marker_noise_m),
                                                   h.y + o.foot_length_m + noise(o.marker_noise_m),
                                                   h.z - 0.02 + noise(o.marker_noise_m)};
    }
  }
  if (o.marker_gaps > 0) {
    const int ps = static_cast<int>(o.prosthetic_side);
    MarkerTrajectory& gm = s.markers.markers[4 + ps];
    g.truth.gap_marker = gm.name;
    const auto gap_frames = static_cast<size_t>(std::ceil(o.marker_gap_s * rate_m));
    // Evenly spread over the recording (deterministic, never overlapping).
    for (size_t i = 0; i < o.marker_gaps; ++i) {
      const double frac = (static_cast<double>(i) + 0.5) / static_cast<double>(o.marker_gaps);
      const auto start = static_cast<size_t>(frac * static_cast<double>(n_markers - gap_frames));
      for (size_t k = start; k < start + gap_frames && k < n_markers; ++k) {
        gm.position_m[k] = Vec3{};
      }
      g.truth.gap_intervals_s.emplace_back(s.markers.time_s[start],
                                           s.markers.time_s[start + gap_frames - 1]);
    }
  }

  // Prosthesis log.
  if (o.include_prosthesis) {
    const Foot& pf = feet[static_cast<int>(o.prosthetic_side)];
    const auto n = static_cast<size_t>(std::floor(t_end * o.prosthesis_rate_hz)) + 1;
    ProsthesisLog& log = s.prosthesis;
    log.time_s.resize(n);
    log.ankle_angle_rad.resize(n);
    log.motor_position_m.resize(n);
    log.ankle_moment_nm.resize(n);
    log.tibia_gyro_rad_per_s.resize(n);
    for (size_t k = 0; k < n; ++k) {
      const double tk = static_cast<double>(k) / o.prosthesis_rate_hz;
      const FootPhase p = pf.At(tk);
      const double q = AnkleAngle(p);
      const double m = AnkleMoment(p, o.moment_reference_angle_rad);
      log.time_s[k] = tk;
      log.ankle_angle_rad[k] = q + noise(o.angle_noise_rad);
      log.ankle_moment_nm[k] = m + noise(o.moment_noise_nm);
      // A ballscrew-like drive: motor travel follows the angle, less the
      // series-spring deflection under load.
      log.motor_position_m[k] = 0.03 * q - m / 60000.0;
      const double phi = pf.CyclePhase(tk);
      log.tibia_gyro_rad_per_s[k] =
          units::DegToRad(30.0) * 2.0 * kPi / p.stride->duration_s * std::cos(2.0 * kPi * phi);
    }
  }

  // Force mat.
  {
    const auto n = o.include_force_mat
                       ? static_cast<size_t>(std::floor(t_end * o.cop_rate_hz)) + 1
                       : 0;
    CopTrack& cop = s.cop;
    cop.time_s.resize(n);
    FootCop* foot_cop[2] = {&cop.left, &cop.right};
    for (FootCop* f : foot_cop) {
      f->cop_ml_m.assign(n, kNaN);
      f->cop_ap_m.assign(n, kNaN);
      f->force_vt_n.assign(n, 0.0);
    }
    const double weight_n = o.body_mass_kg * units::kGravity_m_per_s2;
    for (size_t k = 0; k < n; ++k) {
      const double tk = static_cast<double>(k) / o.cop_rate_hz;
      cop.time_s[k] = tk;
      for (int side = 0; side < 2; ++side) {
        const FootPhase p = feet[side].At(tk);
        double force = 0.0;
        if (p.stance && p.progress > 0.0) {
          force = weight_n * ForceShape(p.progress);
          const Vec3 h = heel(side, tk);
          foot_cop[side]->cop_ml_m[k] =
              h.x + (side == 0 ? -1.0 : 1.0) * 0.01 * p.progress + noise(o.cop_noise_m);
          foot_cop[side]->cop_ap_m[k] =
              h.y + 0.9 * o.foot_length_m * p.progress + noise(o.cop_noise_m);
        }
        foot_cop[side]->force_vt_n[k] = std::max(0.0, force + noise(o.force_noise_n));
      }
    }
  }

  if (o.record_events) {
    for (int side = 0; side < 2; ++side) {
      for (double ts : g.truth.foot_strike_s[side])
        s.recorded_events.push_back({ts, static_cast<Side>(side), EventKind::kFootStrike});
      for (double ts : g.truth.toe_off_s[side])
        s.recorded_events.push_back({ts, static_cast<Side>(side), EventKind::kToeOff});
    }
    std::sort(s.recorded_events.begin(), s.recorded_events.end(),
              [](const GaitEvent& a, const GaitEvent& b) { return a.time_s < b.time_s; });
  }
  return g;
}

}  // namespace ankletune::datasets::synth
