// The intact side's walking controller: a SIMBICON-style state machine
// (Yin, Loken & van de Panne, "SIMBICON: Simple Biped Locomotion Control",
// SIGGRAPH 2007) in 3-D, with foot placement from the centre of mass.
//
// Each step is a double-support phase (the trailing foot pushes off; it ends
// once the leading foot carries 70 % of the weight) and a swing phase that
// ends at the swing foot's strike. Laws, per control tick:
// - Trunk: the pelvis/trunk orientation is held in the world frame by the
//   stance hip, tau_stance = -tau_torso - tau_swing (SIMBICON eq. 2), with
//   tau_torso = Kp (theta_d - theta) - Kd omega about pitch and roll
//   (least squares over the two hip axes; yaw is held by foot friction).
// - Swing foot: a smooth ankle trajectory from lift-off to a landing point
//   set by SIMBICON's balance feedback in the sagittal and coronal planes,
//     y_land = y_com + d0_y + c_v (v_y - v_des)        (speed)
//     x_land = x_com + side * w0 + c_vx v_x + c_px x_com  (lateral balance)
//              + b_x,  b_x += c_ix x_com at each strike   (off by default)
//   with |x_land| >= lane_min_ankle_m (each foot on its own belt; off by
//   default), mapped to hip/knee targets by leg_ik.h and tracked by joint PD.
// - A slow integral on the stride-mean speed adapts d0_y so the walker keeps
//   the belt speed, and the trunk leans forward in proportion to a speed
//   deficit (SIMBICON's speed control).
// - Right ankle: a biological ankle model, a stance spring-damper about a
//   neutral angle that shifts to plantarflexion in push-off, and a swing PD
//   that keeps the foot level with the toes slightly up for heel strike.
// - Loading response: at each strike the new stance knee's and intact
//   ankle's targets start at the angles they landed with and move to the
//   stance targets over 0.15 s (an abrupt switch bounced the heel).
// - Pre-swing (double support, trailing leg): the knee's target ramps to
//   WalkingOptions::pre_swing_knee_rad, so that a person's knee flexion by
//   toe-off turns the ankle's push-off into swing instead of lifting the
//   body (the default keeps the earlier walker's 0.35 rad).
// - Terminal swing (WalkingOptions::terminal_swing_knee_rad, off by
//   default): from 20 % to 90 % of the planned swing the landing point is
//   moved ahead, where needed, until the leg reaches it with the knee at
//   that angle, so the swing knee extends with the foot above the belt and
//   lands heel first on a forward-inclined shank (a flexed knee at the strike
//   landed the foot toes first: the ankle dorsiflexed against the AC's
//   stiffness, the tibia rotated back and the TC's estimate wrapped).
// The left (prosthetic) ankle is left to the caller. Seeded Gaussian noise on
// the per-step targets (step length, width, swing time, trunk lean) gives
// stride-to-stride variability.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "sim/walker_model.h"

namespace ankletune::sim {

// The person-like pre-swing of WalkingOptions (trailing knee target, gain).
inline constexpr double kPersonPreSwingKneeRad = 0.7;
inline constexpr double kPersonPreSwingKneeKp = 200.0;
// The terminal swing of WalkingOptions that goes with the person-like
// pre-swing (the knee of the leg that reaches the landing point).
inline constexpr double kPersonTerminalSwingKneeRad = 0.45;
// Each foot on its own belt (split-belt lanes; sim/README.md): a person's
// foot progression angle (6 deg, Perry & Burnfield: 5-7 deg) turns the inner
// toe sphere 17 mm away from the midline, and the coronal placement aims
// wider (w0 0.065 m: steps about 0.19 m), corrects the CoM's offset harder
// (c_px 0.2) and walks its steady drift back (c_ix 0.03), and never lands
// an ankle within kOwnBeltMinAnkleM of the midline (the inner toe sphere
// then clears the belts' 20 mm gap with 11 mm to spare at 6 deg toe-out).
// Measured with build/examples/sim_status 200 SEED --own-belt, seeds 1-3.
inline constexpr double kOwnBeltToeOutRad = 6.0 * 3.14159265358979323846 / 180.0;
inline constexpr double kOwnBeltHalfWidthM = 0.065;
inline constexpr double kOwnBeltPositionGain = 0.2;
inline constexpr double kOwnBeltIntegralGain = 0.03;
inline constexpr double kOwnBeltMinAnkleM = 0.04;
// The largest toe-out WalkingOptions accepts (20 deg; a person's foot
// progression angle is about 5-7 deg).
inline constexpr double kMaxToeOutRad = 20.0 * 3.14159265358979323846 / 180.0;
// The pre-swing that goes with the terminal swing (the person-like
// configuration). At the intact strike the prosthesis holds about the body
// weight times its toe lever (the trailing foot's load is its ankle moment
// over the lever), so the leading leg loads only as fast as the trailing
// knee flexes and lets the ankle plantarflex without lifting the body:
// kPersonPreSwing* held the knee against the load's extension moment and
// the prosthetic foot carried 0.69-0.85 of the load through its push-off,
// this target 0.34-0.52; the gait shifts with it so that the intact foot
// strikes before the push (sim/README.md, "Why the leading leg does not
// load"). Without the terminal swing it made the TC fall sooner.
inline constexpr double kPersonLikePreSwingKneeRad = 0.9;
inline constexpr double kPersonLikePreSwingKneeKp = 400.0;

struct WalkingOptions {
  double speed_m_per_s = 0.65;
  double swing_time_s = 0.48;
  double double_support_s = 0.16;
  double step_half_width_m = 0.045;    // w0 (steps about 0.15 m wide)
  double placement_speed_gain_s = 0.4;   // c_v
  double lateral_velocity_gain_s = 0.2; // c_vx
  double lateral_position_gain = 0.1;    // c_px
  // c_ix: each strike adds c_ix x_com to a landing offset of both feet
  // (clamped to ±kMaxLateralOffsetM), so a steady drift of the CoM toward
  // one belt is walked back to the midline; 0 = off.
  double lateral_integral_gain = 0.0;
  // Lane limit: the landing ankle at least this far from the midline (m);
  // 0 = off.
  double lane_min_ankle_m = 0.0;
  double speed_integral_gain = 0.08;     // d0_y change per (m/s error · step)
  double clearance_m = 0.09;   // lowest foot point above the belt at mid-swing
  double trunk_lean_rad = 0.05;
  double lean_speed_gain_rad_s_per_m = 0.3;  // extra lean per m/s below the speed
  // Pre-swing: the trailing knee's PD target ramps from 0.35 rad at the
  // start of double support to pre_swing_knee_rad at its planned end, with
  // stiffness pre_swing_knee_kp (N·m/rad). The defaults hold it at 0.35 rad
  // with 120 N·m/rad (the walker the tuning figures were measured on);
  // kPersonPreSwing* flex it toward a person's ≈ 40 deg at toe-off, which the
  // healthy TC reference needs (sim/README.md, "Status against issue 21").
  double pre_swing_knee_rad = 0.35;
  double pre_swing_knee_kp = 120.0;
  // Terminal swing: the swing leg reaches its landing point with the knee
  // at most at this angle (rad); negative (the default) leaves the landing
  // point to the balance law alone.
  double terminal_swing_knee_rad = -1.0;
  // Toe-out: the foot progression angle (rad) of both feet, applied to the
  // model's feet by Simulate (WalkerGeometry::toe_out_rad); 0 = straight.
  double toe_out_rad = 0.0;
  double noise_scale = 1.0;   // 0 gives a deterministic, noise-free walker
  bool IsValid(std::string* error) const;
};

// The options with each foot kept on its own belt (kOwnBelt*), toe-out
// included.
WalkingOptions WithOwnBeltLanes(WalkingOptions options);

struct FootLoad {
  double force_n = 0.0;  // vertical contact force on the foot
  double cop_x_m = 0.0;  // valid when force_n > 0
  double cop_y_m = 0.0;
};

class WalkingController {
 public:
  WalkingController(const mjModel* model, const WalkerGeometry& geometry,
                    const WalkingOptions& options, std::uint64_t seed);

  // Writes d->ctrl for every joint but the left ankle, from the state after
  // mj_step1 (positions, velocities, subtree CoM velocity) and the foot loads
  // of the last constraint solve. feet[0] = left, feet[1] = right.
  void Step(const mjModel* model, mjData* data, const FootLoad feet[2]);

  // Puts the walker in left mid-stance: left foot flat under the hip, right
  // foot lifted behind in early swing, pelvis moving forward at the target
  // speed. Sets the state machine to match. Calls mj_forward.
  void SetInitialPose(const mjModel* model, mjData* data);

  // The dorsiflexion-positive moment the biological ankle model would apply
  // to the left ankle at the last Step() (the prosthesis is ramped in from
  // it during the warm-up).
  double left_bio_ankle_nm() const { return left_bio_ankle_nm_; }

  int steps_taken() const { return steps_; }
  // True while the side's foot is in stance or double support.
  bool InStance(int side_index) const;

 private:
  struct LegIds {
    int jnt[4];       // hip_add, hip_flex, knee, ankle
    int qadr[4];
    int vadr[4];
    int act[4];
    int foot_body;
    int contact_geoms[3];  // heel, medial toe, lateral toe
    int belt_body;
  };
  enum class Phase { kDoubleSupport, kSwing };

  void BeginStep(const mjData* d);
  void StartSwing(const mjData* d);

  WalkingOptions opt_;
  WalkerGeometry geom_;
  LegIds leg_[2];
  int pelvis_body_ = 0;
  int root_qadr_ = 0;
  int root_vadr_ = 0;
  Phase phase_ = Phase::kDoubleSupport;
  int stance_ = 0;             // 0 left, 1 right
  double phase_start_s_ = 0.0;
  double swing_start_[3] = {0, 0, 0};
  double swing_start_sole_z_ = 0.0;
  int steps_ = 0;
  double left_bio_ankle_nm_ = 0.0;
  // Per-step noisy targets.
  double step_d0_y_m_ = 0.12;
  double noisy_d0_y_m_ = 0.12;
  double noisy_width_m_ = 0.08;
  double noisy_swing_s_ = 0.48;
  double noisy_lean_rad_ = 0.05;
  double stride_distance_start_y_ = 0.0;
  double step_start_time_s_ = 0.0;
  double strike_knee_rad_ = 0.0;  // the new stance knee's angle at its strike
  double strike_ankle_rad_ = 0.0;  // and its ankle's
  double filtered_speed_m_per_s_ = 0.0;
  double lateral_offset_m_ = 0.0;  // the integral's landing offset (x)
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace ankletune::sim
