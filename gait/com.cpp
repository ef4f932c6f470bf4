#include "gait/com.h"

#include <algorithm>
#include <cmath>

#include "datasets/units.h"
#include "gait/filtfilt.h"
#include "gait/signal.h"

namespace ankletune::gait {

using datasets::InputError;

ComTrack ComFromPelvis(const std::vector<double>& time_s,
                       const std::array<const datasets::MarkerTrajectory*, 4>& pelvis,
                       double dt_s) {
  if (!(dt_s > 0.0)) throw InputError("CoM: Δt " + std::to_string(dt_s) + " s must be > 0");
  if (time_s.size() < 2) throw InputError("CoM: fewer than 2 marker samples");
  for (const auto* m : pelvis) {
    if (m->position_m.size() != time_s.size()) {
      throw InputError("CoM: marker " + m->name + " has " + std::to_string(m->position_m.size()) +
                       " samples, the clock " + std::to_string(time_s.size()));
    }
  }
  ComTrack c;
  c.time_s = time_s;
  for (auto& axis : c.position_m) axis.resize(time_s.size());
  for (size_t i = 0; i < time_s.size(); ++i) {
    double sx = 0.0, sy = 0.0, sz = 0.0;
    for (const auto* m : pelvis) {
      sx += m->position_m[i].x;
      sy += m->position_m[i].y;
      sz += m->position_m[i].z;
    }
    // NaN in any marker propagates: a CoM from three markers is not eq. 1.
    c.position_m[0][i] = sx / 4.0;
    c.position_m[1][i] = sy / 4.0;
    c.position_m[2][i] = sz / 4.0;
  }
  for (size_t a = 0; a < 3; ++a) c.velocity_m_per_s[a] = FirstDifference(c.position_m[a], dt_s);
  return c;
}

ComTrack FilteredCom(const ComTrack& raw, int order, double cutoff_hz, double rate_hz) {
  ComTrack c;
  c.time_s = raw.time_s;
  for (size_t a = 0; a < 3; ++a) {
    c.position_m[a] = LowPass(order, cutoff_hz, rate_hz, raw.position_m[a]);
    c.velocity_m_per_s[a] = FirstDifference(c.position_m[a], 1.0 / rate_hz);
  }
  return c;
}

namespace {

// Linear interpolation on a uniform-or-not increasing clock; NaN outside or
// next to a NaN.
double Interpolate(const std::vector<double>& t, const std::vector<double>& x, double at) {
  const double tol = SameSampleTolerance_s(t);
  if (t.empty() || at < t.front() - tol || at > t.back() + tol) return datasets::kNaN;
  at = std::clamp(at, t.front(), t.back());
  size_t lo = 0, hi = t.size() - 1;
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    (t[mid] <= at ? lo : hi) = mid;
  }
  if (hi == lo || at - t[lo] <= tol) return x[lo];
  if (t[hi] - at <= tol) return x[hi];
  const double w = (at - t[lo]) / (t[hi] - t[lo]);
  return x[lo] + w * (x[hi] - x[lo]);
}

}  // namespace

PendulumLength PendulumLengthAtStrikes(const ComTrack& com, const datasets::MarkerTrajectory& heel,
                                       const std::vector<double>& strike_times_s) {
  if (heel.position_m.size() != com.size()) {
    throw InputError("pendulum length: heel marker " + heel.name + " has " +
                     std::to_string(heel.position_m.size()) + " samples, the CoM " +
                     std::to_string(com.size()));
  }
  std::array<std::vector<double>, 3> h;
  for (auto& axis : h) axis.resize(com.size());
  for (size_t i = 0; i < com.size(); ++i) {
    h[0][i] = heel.position_m[i].x;
    h[1][i] = heel.position_m[i].y;
    h[2][i] = heel.position_m[i].z;
  }
  PendulumLength out;
  double sum = 0.0;
  for (double t : strike_times_s) {
    double d2 = 0.0;
    for (size_t a = 0; a < 3; ++a) {
      const double diff = Interpolate(com.time_s, com.position_m[a], t) -
                          Interpolate(com.time_s, h[a], t);
      d2 += diff * diff;
    }
    if (!std::isfinite(d2)) continue;
    sum += std::sqrt(d2);
    ++out.n_strikes;
  }
  if (out.n_strikes == 0) {
    throw InputError("pendulum length: no foot strike with both the CoM and heel marker " +
                     heel.name + " present (" + std::to_string(strike_times_s.size()) +
                     " strikes)");
  }
  out.l_m = sum / static_cast<double>(out.n_strikes);
  return out;
}

std::vector<double> ExtrapolatedCom(const std::vector<double>& position_m,
                                    const std::vector<double>& velocity_m_per_s, double l_m) {
  if (!(l_m > 0.0)) throw InputError("XcoM: pendulum length " + std::to_string(l_m) + " m must be > 0");
  if (position_m.size() != velocity_m_per_s.size()) {
    throw InputError("XcoM: position and velocity lengths differ");
  }
  const double omega0 = std::sqrt(datasets::units::kGravity_m_per_s2 / l_m);
  std::vector<double> out(position_m.size());
  for (size_t i = 0; i < out.size(); ++i) out[i] = position_m[i] + velocity_m_per_s[i] / omega0;
  return out;
}

const char* XcomApFormName(XcomApForm form) {
  return form == XcomApForm::kTreadmill ? "treadmill" : "paper";
}

XcomApForm ParseXcomApForm(const std::string& name, const std::string& where) {
  if (name == "paper") return XcomApForm::kPaper;
  if (name == "treadmill") return XcomApForm::kTreadmill;
  throw InputError(where + ": '" + name +
                   "', expected 'paper' (eq. 6 in the lab frame) or 'treadmill' (Hof: the belt "
                   "speed added to the CoM velocity)");
}

std::vector<double> ExtrapolatedComAp(const std::vector<double>& position_m,
                                      const std::vector<double>& velocity_m_per_s, double l_m,
                                      XcomApForm form, double belt_speed_m_per_s) {
  if (form == XcomApForm::kPaper) return ExtrapolatedCom(position_m, velocity_m_per_s, l_m);
  if (!(belt_speed_m_per_s > 0.0) || !std::isfinite(belt_speed_m_per_s)) {
    throw InputError("XcoM_AP (treadmill form): belt speed " + std::to_string(belt_speed_m_per_s) +
                     " m/s, expected > 0 (session.toml speed_m_per_s)");
  }
  std::vector<double> relative(velocity_m_per_s);
  for (double& v : relative) v += belt_speed_m_per_s;
  return ExtrapolatedCom(position_m, relative, l_m);
}

}  // namespace ankletune::gait
