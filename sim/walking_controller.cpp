// SIMBICON-style walking controller (see walking_controller.h).
#include "sim/walking_controller.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <cstdio>
#include <cstdlib>

#include "sim/leg_ik.h"

namespace ankletune::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kStrikeForceN = 40.0;
constexpr double kMinSwingFraction = 0.7;  // of the planned swing time
constexpr double kMaxSwingFraction = 2.0;
constexpr double kMinStepWidthM = 0.06;
constexpr double kSpeedFilterS = 0.7;  // about half a stride
constexpr double kMaxStepWidthM = 0.40;
constexpr double kMaxLateralOffsetM = 0.1;
constexpr double kLandingPhase = 0.9;    // of the planned swing: foot at the belt
constexpr double kDescentMPerS = 0.15;   // then sinks at this speed until the strike
constexpr double kMaxDescentM = 0.03;
// Double support ends when the leading foot carries this share of the
// weight (and the planned time has passed), or at kMaxDoubleSupportFactor
// times the planned time: lifting the trailing foot before the weight has
// moved dropped the body onto the leading leg at once.
constexpr double kLeadingLoadShare = 0.7;
constexpr double kMaxDoubleSupportFactor = 2.0;

// Joint PD gains (N·m/rad, N·m·s/rad).
constexpr double kTorsoKp = 900.0, kTorsoKd = 90.0;
constexpr double kTorsoRollKp = 1500.0, kTorsoRollKd = 120.0;
constexpr double kSwingHipKp = 320.0, kSwingHipKd = 22.0;
constexpr double kSwingKneeKp = 220.0, kSwingKneeKd = 12.0;
constexpr double kStanceKneeKp = 350.0, kStanceKneeKd = 35.0;
constexpr double kStanceKneeRad = 0.12;
// The new stance knee and intact ankle yield at the strike (loading
// response): their targets move from the angles they landed with to the
// stance targets over kStrikeYieldS. Switching the targets at once extended
// the landing knee with 350 N·m/rad and snapped the intact ankle to its
// neutral angle: the heel was driven into the belt (single samples 2.7
// body weights) and bounced off it for 30-50 ms, the prosthetic foot under
// the AC in 2 of 3 strides on rigid ground, the intact foot under AC10 in
// 1 of 3.
constexpr double kStrikeYieldS = 0.15;
constexpr double kTrailHipKp = 120.0, kTrailHipKd = 10.0;
constexpr double kTrailKneeKd = 8.0;
constexpr double kTrailKneeRad = 0.35;  // at the start of double support
// Biological ankle (right): stance quasi-stiffness ≈ 6 N·m/deg.
constexpr double kBioAnkleK = 340.0, kBioAnkleB = 6.0;
constexpr double kBioNeutralRad = 0.03;
// Push-off comes from the stance spring about the neutral angle. An extra
// plantarflexion shift over double support (-0.15 rad) vaulted the body off
// the leading prosthetic heel before it had taken the weight (the heel
// bounced in every stride, then the body dropped onto it at 1.5-2 body
// weights and the belt sank 1.35-1.6 W/k).
constexpr double kBioPushOffRad = 0.0;
// Terminal swing: the landing point's move ahead ramps in between these
// fractions of the planned swing (from 0.3 or 0.5 on, the AC cells fell
// within 10-20 s as often as without it; sim/README.md).
constexpr double kTerminalReachStart = 0.2;
constexpr double kTerminalReachEnd = 0.9;
constexpr double kSwingAnkleKp = 40.0, kSwingAnkleKd = 1.5;
constexpr double kSwingFootPitchRad = 0.12;

double Smooth(double s) {
  s = std::clamp(s, 0.0, 1.0);
  return s * s * (3.0 - 2.0 * s);
}

// Least-squares joint torques x for two hinge axes c0, c1 (world) that best
// produce the moment b: (A^T A) x = A^T b with A = [c0 c1].
void Solve2(const double c0[3], const double c1[3], const double b[3], double x[2]) {
  auto dot = [](const double* u, const double* v) { return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]; };
  const double a00 = dot(c0, c0), a01 = dot(c0, c1), a11 = dot(c1, c1);
  const double r0 = dot(c0, b), r1 = dot(c1, b);
  const double det = a00 * a11 - a01 * a01;
  if (std::abs(det) < 1e-6) {
    x[0] = r0;
    x[1] = r1;
    return;
  }
  x[0] = (a11 * r0 - a01 * r1) / det;
  x[1] = (a00 * r1 - a01 * r0) / det;
}

}  // namespace

bool WalkingOptions::IsValid(std::string* error) const {
  auto fail = [error](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (!(speed_m_per_s > 0.1 && speed_m_per_s < 1.5))
    return fail("speed_m_per_s must be in (0.1, 1.5), got " + std::to_string(speed_m_per_s));
  if (!(swing_time_s > 0.2 && swing_time_s < 1.0))
    return fail("swing_time_s must be in (0.2, 1.0), got " + std::to_string(swing_time_s));
  if (!(double_support_s >= 0.0 && double_support_s < 0.5))
    return fail("double_support_s must be in [0, 0.5), got " + std::to_string(double_support_s));
  if (!(pre_swing_knee_rad >= 0.0 && pre_swing_knee_rad <= 1.2))
    return fail("pre_swing_knee_rad must be in [0, 1.2], got " + std::to_string(pre_swing_knee_rad));
  if (!(pre_swing_knee_kp > 0.0 && pre_swing_knee_kp <= 600.0))
    return fail("pre_swing_knee_kp must be in (0, 600], got " + std::to_string(pre_swing_knee_kp));
  if (!(terminal_swing_knee_rad <= 1.2))  // negative: off
    return fail("terminal_swing_knee_rad must be negative (off) or at most 1.2, got " +
                std::to_string(terminal_swing_knee_rad));
  if (!(lateral_integral_gain >= 0.0 && lateral_integral_gain <= 1.0))
    return fail("lateral_integral_gain must be in [0, 1], got " + std::to_string(lateral_integral_gain));
  if (!(toe_out_rad >= 0.0 && toe_out_rad <= kMaxToeOutRad))
    return fail("toe_out_rad must be in [0, " + std::to_string(kMaxToeOutRad) + "], got " +
                std::to_string(toe_out_rad));
  if (!(lane_min_ankle_m >= 0.0 && lane_min_ankle_m <= 0.2))
    return fail("lane_min_ankle_m must be in [0, 0.2], got " + std::to_string(lane_min_ankle_m));
  if (!(noise_scale >= 0.0 && noise_scale <= 5.0))
    return fail("noise_scale must be in [0, 5], got " + std::to_string(noise_scale));
  return true;
}

WalkingOptions WithOwnBeltLanes(WalkingOptions o) {
  o.toe_out_rad = kOwnBeltToeOutRad;
  o.step_half_width_m = kOwnBeltHalfWidthM;
  o.lateral_position_gain = kOwnBeltPositionGain;
  o.lateral_integral_gain = kOwnBeltIntegralGain;
  o.lane_min_ankle_m = kOwnBeltMinAnkleM;
  return o;
}

WalkingController::WalkingController(const mjModel* m, const WalkerGeometry& geometry,
                                     const WalkingOptions& options, std::uint64_t seed)
    : opt_(options), geom_(geometry), rng_(seed) {
  std::string error;
  if (!opt_.IsValid(&error)) throw std::invalid_argument("WalkingOptions: " + error);
  static const char* kJoints[4] = {"hip_add", "hip_flex", "knee", "ankle"};
  for (int s = 0; s < 2; ++s) {
    const std::string p = s == 0 ? "l_" : "r_";
    for (int j = 0; j < 4; ++j) {
      const std::string name = p + kJoints[j];
      const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      const int act = mj_name2id(m, mjOBJ_ACTUATOR, name.c_str());
      if (id < 0 || act < 0) throw std::runtime_error("walker model lacks joint " + name);
      leg_[s].jnt[j] = id;
      leg_[s].qadr[j] = m->jnt_qposadr[id];
      leg_[s].vadr[j] = m->jnt_dofadr[id];
      leg_[s].act[j] = act;
    }
    leg_[s].foot_body = mj_name2id(m, mjOBJ_BODY, (p + "foot").c_str());
    leg_[s].belt_body = mj_name2id(m, mjOBJ_BODY, s == 0 ? "belt_left" : "belt_right");
    static const char* kContacts[3] = {"heel", "toe_in", "toe_out"};
    for (int g = 0; g < 3; ++g) {
      leg_[s].contact_geoms[g] = mj_name2id(m, mjOBJ_GEOM, (p + kContacts[g]).c_str());
      if (leg_[s].contact_geoms[g] < 0) throw std::runtime_error("walker model lacks " + p + kContacts[g]);
    }
  }
  pelvis_body_ = mj_name2id(m, mjOBJ_BODY, "pelvis");
  const int root = mj_name2id(m, mjOBJ_JOINT, "root");
  if (pelvis_body_ < 0 || root < 0) throw std::runtime_error("walker model lacks the pelvis");
  root_qadr_ = m->jnt_qposadr[root];
  root_vadr_ = m->jnt_dofadr[root];
  step_d0_y_m_ = 0.15;
  noisy_d0_y_m_ = step_d0_y_m_;
  noisy_width_m_ = opt_.step_half_width_m;
  noisy_swing_s_ = opt_.swing_time_s;
  noisy_lean_rad_ = opt_.trunk_lean_rad;
  filtered_speed_m_per_s_ = opt_.speed_m_per_s;
}

void WalkingController::SetInitialPose(const mjModel* m, mjData* d) {
  mj_resetData(m, d);
  const double l1 = geom_.thigh_length_m, l2 = geom_.shank_length_m;
  const double reach_m =
      std::sqrt(l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(kStanceKneeRad));
  d->qpos[root_qadr_ + 2] = geom_.ankle_height_m + reach_m + 0.001;
  const double stance_p[3] = {0.03, 0.02, -reach_m};
  const double swing_p[3] = {0.0, -0.12, -reach_m + 0.05};
  for (int s = 0; s < 2; ++s) {
    const int side = s == 0 ? -1 : 1;
    const LegAngles a = SolveLegIk(s == 0 ? stance_p : swing_p, l1, l2, side);
    d->qpos[leg_[s].qadr[0]] = a.hip_add_rad;
    d->qpos[leg_[s].qadr[1]] = a.hip_flex_rad;
    d->qpos[leg_[s].qadr[2]] = a.knee_rad;
    d->qpos[leg_[s].qadr[3]] = -(a.hip_flex_rad - a.knee_rad);  // foot flat
  }
  d->qpos[root_qadr_ + 0] = -0.05;  // CoM over the stance foot
  d->qvel[root_vadr_ + 1] = opt_.speed_m_per_s;
  mj_forward(m, d);
  mj_subtreeVel(m, d);
  stance_ = 0;
  BeginStep(d);
  StartSwing(d);
  phase_start_s_ = -0.3 * noisy_swing_s_;
}

bool WalkingController::InStance(int side_index) const {
  return side_index == stance_ || phase_ == Phase::kDoubleSupport;
}

void WalkingController::BeginStep(const mjData* d) {
  // Speed integral on the step just finished.
  const double* com = d->subtree_com + 3 * pelvis_body_;
  const double dt = d->time - step_start_time_s_;
  if (steps_ > 0 && dt > 0.2) {
    const double v = (com[1] - stride_distance_start_y_) / dt;
    step_d0_y_m_ += opt_.speed_integral_gain * (v - opt_.speed_m_per_s);
    step_d0_y_m_ = std::clamp(step_d0_y_m_, 0.0, 0.35);
  }
  stride_distance_start_y_ = com[1];
  if (steps_ > 0 && opt_.lateral_integral_gain > 0.0)
    lateral_offset_m_ = std::clamp(lateral_offset_m_ + opt_.lateral_integral_gain * com[0],
                                   -kMaxLateralOffsetM, kMaxLateralOffsetM);
  strike_knee_rad_ = d->qpos[leg_[stance_].qadr[2]];
  strike_ankle_rad_ = d->qpos[leg_[stance_].qadr[3]];
  step_start_time_s_ = d->time;
  ++steps_;
  const double n = opt_.noise_scale;
  noisy_d0_y_m_ = step_d0_y_m_ + n * 0.010 * normal_(rng_);
  noisy_width_m_ = opt_.step_half_width_m + n * 0.008 * normal_(rng_);
  noisy_swing_s_ = opt_.swing_time_s + n * 0.012 * normal_(rng_);
  noisy_lean_rad_ = opt_.trunk_lean_rad + n * 0.01 * normal_(rng_);
  phase_ = Phase::kDoubleSupport;
  phase_start_s_ = d->time;
}

void WalkingController::StartSwing(const mjData* d) {
  const int sw = 1 - stance_;
  const double* ankle = d->xpos + 3 * leg_[sw].foot_body;
  std::copy(ankle, ankle + 3, swing_start_);
  swing_start_sole_z_ = 1e9;
  for (int g : leg_[sw].contact_geoms)
    swing_start_sole_z_ = std::min(swing_start_sole_z_, d->geom_xpos[3 * g + 2]);
  swing_start_sole_z_ -= geom_.contact_radius_m;
  phase_ = Phase::kSwing;
  phase_start_s_ = d->time;
}

void WalkingController::Step(const mjModel* m, mjData* d, const FootLoad feet[2]) {
  const double t = d->time;
  const int sw = 1 - stance_;
  if (phase_ == Phase::kDoubleSupport) {
    const double ds_s = t - phase_start_s_;
    const double total_n = feet[stance_].force_n + feet[sw].force_n;
    const bool weight_moved = total_n > 50.0 && feet[stance_].force_n >= kLeadingLoadShare * total_n;
    if ((ds_s >= opt_.double_support_s && weight_moved) ||
        ds_s >= kMaxDoubleSupportFactor * opt_.double_support_s)
      StartSwing(d);
  } else {
    const double phi = (t - phase_start_s_) / noisy_swing_s_;
    // A scuff early in swing or behind the stance foot is not a strike.
    const double ahead_m = d->xpos[3 * leg_[sw].foot_body + 1] -
                           d->xpos[3 * leg_[stance_].foot_body + 1];
    if ((phi > kMinSwingFraction && (ahead_m > 0.05 || phi > 1.0) &&
         feet[sw].force_n > kStrikeForceN) ||
        phi > kMaxSwingFraction) {
      stance_ = sw;
      BeginStep(d);
    }
  }
  const int st = stance_;
  const int other = 1 - st;

  const double* R = d->xmat + 9 * pelvis_body_;
  const double* com = d->subtree_com + 3 * pelvis_body_;
  const double* vcom = d->subtree_linvel + 3 * pelvis_body_;
  // Free-joint angular velocity is in the pelvis frame; rotate to world.
  const double* wl = d->qvel + root_vadr_ + 3;
  const double w[3] = {R[0] * wl[0] + R[1] * wl[1] + R[2] * wl[2],
                       R[3] * wl[0] + R[4] * wl[1] + R[5] * wl[2],
                       R[6] * wl[0] + R[7] * wl[1] + R[8] * wl[2]};
  const double up[3] = {R[2], R[5], R[8]};
  const double pitch_fwd = std::atan2(up[1], up[2]);
  const double roll = std::atan2(up[0], up[2]);
  // SIMBICON's speed control: lean the trunk forward when slow.
  filtered_speed_m_per_s_ += (vcom[1] - filtered_speed_m_per_s_) * (m->opt.timestep / kSpeedFilterS);
  const double lean_rad = std::clamp(
      noisy_lean_rad_ + opt_.lean_speed_gain_rad_s_per_m * (opt_.speed_m_per_s - filtered_speed_m_per_s_),
      -0.05, 0.3);
  const double torso[3] = {kTorsoKp * (pitch_fwd - lean_rad) - kTorsoKd * w[0],
                           -kTorsoRollKp * roll - kTorsoRollKd * w[1],
                           0.0};  // yaw: held by the stance foot's friction

  auto q = [d](const LegIds& l, int j) { return d->qpos[l.qadr[j]]; };
  auto qd = [d](const LegIds& l, int j) { return d->qvel[l.vadr[j]]; };
  auto pd = [&](const LegIds& l, int j, double target, double kp, double kd) {
    const double tau = kp * (target - q(l, j)) - kd * qd(l, j);
    d->ctrl[l.act[j]] = tau;
    return tau;
  };

  // The non-stance leg: trailing in double support, swinging otherwise.
  const LegIds& o = leg_[other];
  const LegIds& sl = leg_[st];
  const int side_o = other == 0 ? -1 : 1;
  // Share of the trunk moment the stance leg carries: all of it in single
  // support; in double support in proportion to its load, so a lightly
  // loaded foot is never asked for moments that would make it slide.
  double stance_share = 1.0;
  double tau_o[2] = {0.0, 0.0};
  if (phase_ == Phase::kDoubleSupport) {
    const double total_n = feet[st].force_n + feet[other].force_n;
    stance_share = total_n > 50.0 ? std::clamp(feet[st].force_n / total_n, 0.0, 1.0) : 0.5;
    double trail_rhs[3];
    for (int k = 0; k < 3; ++k) trail_rhs[k] = -(1.0 - stance_share) * torso[k];
    Solve2(d->xaxis + 3 * o.jnt[0], d->xaxis + 3 * o.jnt[1], trail_rhs, tau_o);
    // Keep the trailing leg from drifting while it carries little load.
    tau_o[0] += stance_share * (kTrailHipKp * (0.0 - q(o, 0)) - kTrailHipKd * qd(o, 0));
    tau_o[1] += stance_share * (-kTrailHipKd * qd(o, 1));
    for (int j = 0; j < 2; ++j) d->ctrl[o.act[j]] = tau_o[j];
    // Pre-swing: the trailing knee's target ramps from kTrailKneeRad to
    // the pre-swing angle over the planned double support.
    const double pre = Smooth((t - phase_start_s_) / std::max(opt_.double_support_s, 1e-3));
    pd(o, 2, kTrailKneeRad + (opt_.pre_swing_knee_rad - kTrailKneeRad) * pre, opt_.pre_swing_knee_kp,
       kTrailKneeKd);
  } else {
    const double phi = (t - phase_start_s_) / noisy_swing_s_;
    const double land_y = com[1] + noisy_d0_y_m_ +
                          opt_.placement_speed_gain_s * (vcom[1] - opt_.speed_m_per_s);
    double land_x = com[0] + side_o * noisy_width_m_ +
                    opt_.lateral_velocity_gain_s * vcom[0] +
                    opt_.lateral_position_gain * com[0];
    if (opt_.lateral_integral_gain > 0.0) land_x += lateral_offset_m_;
    // Never cross over the stance foot nor step absurdly wide.
    const double stance_x = d->xpos[3 * sl.foot_body];
    const double width_m = std::clamp(side_o * (land_x - stance_x), kMinStepWidthM, kMaxStepWidthM);
    land_x = stance_x + side_o * width_m;
    if (opt_.lane_min_ankle_m > 0.0) land_x = side_o * std::max(side_o * land_x, opt_.lane_min_ankle_m);
    const double s = Smooth(phi / 0.85);
    // The trajectory is for the foot's lowest contact sphere, not the ankle:
    // whatever the ankle does (the prosthesis plantarflexes in early swing),
    // the leg lifts enough for the toes to clear the belt.
    double lowest_z = 1e9;
    for (int g : o.contact_geoms) lowest_z = std::min(lowest_z, d->geom_xpos[3 * g + 2]);
    lowest_z -= geom_.contact_radius_m;
    const double ankle_z = d->xpos[3 * o.foot_body + 2];
    const double belt_top_z = d->xpos[3 * o.belt_body + 2];
    // Lift: a bump that peaks early in swing and returns to the belt with
    // zero vertical speed at kLandingPhase; after it the target sinks at
    // kDescentMPerS until the strike, so a late strike lands gently instead
    // of being driven into the belt (the old profile hit at 0.45 m/s and
    // bounced the heel on rigid ground).
    const double u = std::clamp(phi / kLandingPhase, 0.0, 1.0);
    const double bump = std::sin(kPi * std::pow(u, 0.7));
    const double late_s = std::max(0.0, (phi - kLandingPhase) * noisy_swing_s_);
    const double sole_z = belt_top_z + (swing_start_sole_z_ - belt_top_z) * (1.0 - s) +
                          opt_.clearance_m * bump * bump - 0.002 * s -
                          std::min(kDescentMPerS * late_s, kMaxDescentM);
    double target[3];
    target[0] = swing_start_[0] + (land_x - swing_start_[0]) * s;
    target[1] = swing_start_[1] + (land_y - swing_start_[1]) * s;
    target[2] = sole_z + (ankle_z - lowest_z);
    const double* hip = d->xanchor + 3 * o.jnt[0];
    const double rel[3] = {target[0] - hip[0], target[1] - hip[1], target[2] - hip[2]};
    // World to pelvis frame: R^T rel.
    double local[3] = {R[0] * rel[0] + R[3] * rel[1] + R[6] * rel[2],
                       R[1] * rel[0] + R[4] * rel[1] + R[7] * rel[2],
                       R[2] * rel[0] + R[5] * rel[1] + R[8] * rel[2]};
    if (opt_.terminal_swing_knee_rad >= 0.0) {
      // Terminal swing: the point ahead at the target's height and width
      // that the leg reaches with the knee at terminal_swing_knee_rad.
      const double l1 = geom_.thigh_length_m, l2 = geom_.shank_length_m;
      const double reach2 =
          l1 * l1 + l2 * l2 + 2.0 * l1 * l2 * std::cos(opt_.terminal_swing_knee_rad);
      const double rest2 = local[0] * local[0] + local[2] * local[2];
      if (reach2 > rest2) {
        const double ahead_m = std::sqrt(reach2 - rest2);
        const double r = Smooth((phi - kTerminalReachStart) / (kTerminalReachEnd - kTerminalReachStart));
        if (ahead_m > local[1]) local[1] += (ahead_m - local[1]) * r;
      }
    }
    const LegAngles ik =
        SolveLegIk(local, geom_.thigh_length_m, geom_.shank_length_m, side_o);
    tau_o[0] = pd(o, 0, ik.hip_add_rad, kSwingHipKp, kSwingHipKd);
    tau_o[1] = pd(o, 1, ik.hip_flex_rad, kSwingHipKp, kSwingHipKd);
    pd(o, 2, ik.knee_rad, kSwingKneeKp, kSwingKneeKd);
  }

  // Stance hip holds the trunk: sum_j tau_j a_j = -share tau_torso - tau_other
  // (in single support share = 1: SIMBICON's stance-hip law).
  double rhs[3];
  for (int k = 0; k < 3; ++k) {
    rhs[k] = -stance_share * torso[k];
    if (phase_ == Phase::kSwing) {
      for (int j = 0; j < 2; ++j) rhs[k] -= tau_o[j] * d->xaxis[3 * o.jnt[j] + k];
    }
  }
  double tau_s[2];
  Solve2(d->xaxis + 3 * sl.jnt[0], d->xaxis + 3 * sl.jnt[1], rhs, tau_s);
  for (int j = 0; j < 2; ++j) d->ctrl[sl.act[j]] = tau_s[j];
  {
    const double since_strike_s = t - step_start_time_s_;
    const double yield = 1.0 - Smooth(since_strike_s / kStrikeYieldS);
    const double knee_target = kStanceKneeRad + (strike_knee_rad_ - kStanceKneeRad) * yield;
    pd(sl, 2, knee_target, kStanceKneeKp, kStanceKneeKd);
  }

  // Biological ankle model: applied on the right; the left value is what an
  // intact left ankle would do (used while the prosthesis is switched on).
  for (int side = 0; side < 2; ++side) {
    const LegIds& a = leg_[side];
    double tau = 0.0;
    if (side == stance_ || phase_ == Phase::kDoubleSupport) {
      const bool push_off = (side != stance_);  // trailing foot in double support
      // Push-off ramps in over double support so weight shifts smoothly.
      const double ramp =
          push_off ? Smooth((t - phase_start_s_) / std::max(opt_.double_support_s, 1e-3)) : 0.0;
      double neutral = kBioNeutralRad + (kBioPushOffRad - kBioNeutralRad) * ramp;
      if (side == stance_) {
        // Yields at the strike as the knee does (kStrikeYieldS).
        const double yield = 1.0 - Smooth((t - step_start_time_s_) / kStrikeYieldS);
        neutral += (strike_ankle_rad_ - kBioNeutralRad) * yield;
      }
      tau = kBioAnkleK * (neutral - q(a, 3)) - kBioAnkleB * qd(a, 3);
    } else {
      const double* fm = d->xmat + 9 * a.foot_body;
      const double foot_pitch = std::atan2(fm[7], fm[4]);
      tau = kSwingAnkleKp * (kSwingFootPitchRad - foot_pitch) - kSwingAnkleKd * qd(a, 3);
    }
    if (side == 1) {
      d->ctrl[a.act[3]] = tau;
    } else {
      left_bio_ankle_nm_ = tau;
    }
  }
}

}  // namespace ankletune::sim
