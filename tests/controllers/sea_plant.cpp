// Host-only series-elastic ankle plant (see sea_plant.h).
#include "tests/controllers/sea_plant.h"

#include <cmath>

namespace ankletune::controllers::host {

void SeaPlant::Reset(double motor_position_m) {
  x_ = motor_position_m;
  xdot_ = 0.0;
  q_ = std::asin((x0_ - motor_position_m) / r_);
  qdot_ = 0.0;
  pd_force_n_ = 0.0;
  time_since_pd_s_ = 1.0e9;  // sample the PD on the first substep
}

double SeaPlant::spring_moment_nm() const {
  const double d = x_ - x0_ + r_ * std::sin(q_);
  return k_ * d * r_ * std::cos(q_);
}

void SeaPlant::Advance(double duration_s, double motor_command_m, double external_moment_nm) {
  const double k = k_;
  const double r = r_;
  const double dt = 1.0 / config_.integration_rate_hz;
  const double pd_period = 1.0 / config_.pd_rate_hz;
  const int n = static_cast<int>(std::lround(duration_s / dt));
  for (int i = 0; i < n; ++i) {
    if (time_since_pd_s_ >= pd_period - 0.5 * dt) {
      pd_force_n_ = config_.pd_kp_n_per_m * (motor_command_m - x_) - config_.pd_kd_ns_per_m * xdot_;
      time_since_pd_s_ = 0.0;
    }
    time_since_pd_s_ += dt;
    const double d = x_ - x0_ + r * std::sin(q_);
    const double spring_force = k * d;
    const double xddot = (pd_force_n_ - spring_force) / config_.motor_mass_kg;
    const double qddot = (external_moment_nm - spring_force * r * std::cos(q_) -
                          config_.joint_damping_nms_per_rad * qdot_) /
                         config_.foot_inertia_kgm2;
    xdot_ += dt * xddot;
    qdot_ += dt * qddot;
    x_ += dt * xdot_;
    q_ += dt * qdot_;
  }
}

double StanceMomentProfile(double t_s, double stance_s, double peak_nm, double peak_fraction) {
  constexpr double kPi = 3.14159265358979323846;
  if (t_s <= 0.0 || t_s >= stance_s) return 0.0;
  const double s = t_s / stance_s;
  if (s <= peak_fraction) {
    const double a = std::sin(0.5 * kPi * s / peak_fraction);
    return peak_nm * a * a;
  }
  const double c = std::cos(0.5 * kPi * (s - peak_fraction) / (1.0 - peak_fraction));
  return peak_nm * c * c;
}

}  // namespace ankletune::controllers::host
