// Host-only plant for the closed-loop controller tests: an ROA-like
// series-elastic ankle. Not part of the embedded library.
//
//   motor nut (reflected mass m, position x) driven by a PD position loop
//   sampled at pd_rate_hz (zero-order hold):   F = Kp (x_cmd - x) - Kd x'
//   spring (controllers/sea_geometry.h):        d = x - x0 + r sin q
//       m x''  = F - k d                        (the spring pushes the nut back)
//       I q''  = M_ext - k d r cos q - b q'     (q dorsiflexion positive)
// M_ext is an external dorsiflexing moment (the ground reaction in stance);
// at rest the spring moment M = k d r cos q balances it. Integrated in double
// precision with semi-implicit Euler at integration_rate_hz.
#ifndef ANKLETUNE_TESTS_CONTROLLERS_SEA_PLANT_H_
#define ANKLETUNE_TESTS_CONTROLLERS_SEA_PLANT_H_

#include "controllers/sea_geometry.h"

namespace ankletune::controllers::host {

struct SeaPlantConfig {
  SeaGeometry geometry{};
  double motor_mass_kg = 40.0;            // ball screw + rotor, reflected
  double pd_kp_n_per_m = 4.0e7;
  double pd_kd_ns_per_m = 5.6e4;          // damping ratio ~0.7 with 40 kg
  double pd_rate_hz = 5000.0;             // low-level loop, >= 500 Hz
  // Rotational load about the ankle. In stance the foot is held by the
  // ground and the ankle turns the shank (and, through it, the body), so the
  // load is far heavier than the 0.01 kg m^2 of a free foot; 0.5 kg m^2 is a
  // deliberately light stance load, and 5 N m s/rad stands for the damping
  // of the leg's tissue and the shoe. The B_d = 0 admittance loop adds about
  // (K_d - k r^2) x (loop delay, ~2-3 ms) of negative damping, so it needs
  // that much damping in the load: with this load it is stable to K_d ~ 25
  // N m/deg at 1 kHz; with 2 N m s/rad K_d = 20 N m/deg already
  // limit-cycles near 7 Hz, and a free 0.01 kg m^2 foot with 0.5 N m s/rad
  // limit-cycles at every K_d of the paper.
  double foot_inertia_kgm2 = 0.5;
  double joint_damping_nms_per_rad = 5.0;
  double integration_rate_hz = 20000.0;
};

class SeaPlant {
 public:
  explicit SeaPlant(const SeaPlantConfig& config)
      : config_(config),
        k_(static_cast<double>(config.geometry.spring_stiffness_n_per_m)),
        r_(static_cast<double>(config.geometry.lever_arm_m)),
        x0_(static_cast<double>(config.geometry.motor_offset_m)) {}

  // Places the plant at rest at motor position x with no external load
  // (ankle at the unloaded angle).
  void Reset(double motor_position_m);

  // Advances duration_s holding the motor command and the external moment.
  void Advance(double duration_s, double motor_command_m, double external_moment_nm);

  double motor_position_m() const { return x_; }
  double ankle_angle_rad() const { return q_; }
  double ankle_velocity_rad_per_s() const { return qdot_; }
  // Moment the spring applies about the ankle (plantarflexion positive).
  double spring_moment_nm() const;

 private:
  SeaPlantConfig config_;
  double k_;   // spring stiffness, N/m
  double r_;   // lever arm, m
  double x0_;  // motor offset, m
  double x_ = 0.0;
  double xdot_ = 0.0;
  double q_ = 0.0;
  double qdot_ = 0.0;
  double pd_force_n_ = 0.0;
  double time_since_pd_s_ = 0.0;
};

// Stance-like external moment: 0 at t = 0, a smooth rise to peak_nm at
// peak_fraction of the stance, a faster fall to 0 at stance_s, 0 outside.
double StanceMomentProfile(double t_s, double stance_s, double peak_nm,
                           double peak_fraction = 0.75);

}  // namespace ankletune::controllers::host

#endif  // ANKLETUNE_TESTS_CONTROLLERS_SEA_PLANT_H_
