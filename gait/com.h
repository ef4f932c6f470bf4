// Centre of mass from the pelvis markers, its velocity, the extrapolated CoM
// and the pendulum length that scales it.
//
// The paper (Methods, "Stability Measures"):
//   eq. 1  p_CoM(t) = ¼ Σ_m p_m(t),  m ∈ {LASI, RASI, LPSI, RPSI}
//   eq. 2  ṗ_CoM(t) = Δp_CoM(t) / Δt,  Δt = 0.01 s (forward difference at the
//          marker rate, the last sample repeating the previous one)
//   eq. 6  XcoM(t) = p_CoM(t) + ṗ_CoM(t) / ω₀,  ω₀ = √(g / l)   (Hof 2005)
// and, as an option for treadmill walking, Hof's treadmill form of its AP
// component (Hof 2008; Hof, Gazendam & Sinke 2005): the inverted pendulum
// moves relative to the belt, so the belt speed v_belt is added to the
// lab-frame CoM velocity,
//          XcoM_AP(t) = p_CoM,AP(t) + (ṗ_CoM,AP(t) + v_belt) / ω₀,
// with l the mean Euclidean distance between the CoM and the prosthetic
// heel marker at the prosthetic side's foot strikes (paper: 0.97 ± 0.04 m).
// A sample where any pelvis marker is missing is NaN in the CoM.
// Axes: 0 = x (ML), 1 = y (AP), 2 = z (VT); SI units.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "datasets/input_error.h"
#include "datasets/session.h"

namespace ankletune::gait {

inline constexpr std::array<const char*, 4> kPelvisRoles = {"LASI", "RASI", "LPSI", "RPSI"};

struct ComTrack {
  std::vector<double> time_s;
  std::array<std::vector<double>, 3> position_m;
  std::array<std::vector<double>, 3> velocity_m_per_s;
  size_t size() const { return time_s.size(); }
};

// The four pelvis trajectories; `find` maps a role to a trajectory (nullptr
// if absent). Throws datasets::InputError naming the missing role.
template <class Find>
std::array<const datasets::MarkerTrajectory*, 4> PelvisMarkers(Find&& find) {
  std::array<const datasets::MarkerTrajectory*, 4> out{};
  for (size_t i = 0; i < 4; ++i) {
    out[i] = find(kPelvisRoles[i]);
    if (out[i] == nullptr) {
      throw datasets::InputError(std::string("CoM: markers.csv has no ") + kPelvisRoles[i] +
                                 " marker (role " + kPelvisRoles[i] + ")");
    }
  }
  return out;
}

// eq. 1 and eq. 2 on one clock (all trajectories time_s.size() long).
// Throws InputError on size mismatch or a non-positive dt_s.
ComTrack ComFromPelvis(const std::vector<double>& time_s,
                       const std::array<const datasets::MarkerTrajectory*, 4>& pelvis,
                       double dt_s);

// The same CoM position low-passed per axis (Butterworth, zero phase, NaN
// runs filtered alone) before differencing: the Lyapunov input (2nd order,
// 10 Hz in the paper).
ComTrack FilteredCom(const ComTrack& raw, int order, double cutoff_hz, double rate_hz);

struct PendulumLength {
  double l_m = 0.0;
  size_t n_strikes = 0;  // strikes where CoM and heel were both present
};

// Mean |p_CoM − p_heel| at the given strike times (linear interpolation on
// the CoM clock). Throws InputError if no strike has both positions.
PendulumLength PendulumLengthAtStrikes(const ComTrack& com, const datasets::MarkerTrajectory& heel,
                                       const std::vector<double>& strike_times_s);

// eq. 6 for one axis: XcoM = p + v / √(g / l).
std::vector<double> ExtrapolatedCom(const std::vector<double>& position_m,
                                    const std::vector<double>& velocity_m_per_s, double l_m);

// Which XcoM_AP the margins use. kPaper (the default): eq. 6 in the lab
// frame, the paper's. kTreadmill: Hof's treadmill form, the belt speed
// added to the velocity. On a treadmill the lab-frame CoM hardly moves, so
// the paper's XcoM_AP stays near the CoM and its MOS_AP (~200 mm) is not
// comparable with an overground MOS_AP (~690 mm, where the XcoM runs
// v·√(l/g) ahead); the treadmill form restores that lead.
enum class XcomApForm { kPaper, kTreadmill };
const char* XcomApFormName(XcomApForm form);  // "paper", "treadmill"
// Throws InputError naming `where` and the allowed values.
XcomApForm ParseXcomApForm(const std::string& name, const std::string& where);

// XcoM_AP in the given form; `belt_speed_m_per_s` (> 0, the walking speed on
// the treadmill) is used by kTreadmill only.
std::vector<double> ExtrapolatedComAp(const std::vector<double>& position_m,
                                      const std::vector<double>& velocity_m_per_s, double l_m,
                                      XcomApForm form, double belt_speed_m_per_s);

}  // namespace ankletune::gait
