// The simulation loop (see simulate.h).
#include "sim/simulate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <cstdio>
#include <cstdlib>

#include "ankletune_version.h"
#include "datasets/units.h"
#include "sim/butterworth_lowpass.h"
#include "sim/gait_monitor.h"
#include "sim/prosthesis_device.h"
#include "sim/walker_model.h"
#include "sim/walking_controller.h"

namespace ankletune::sim {
namespace {

constexpr double kStrikeForceN = 50.0;   // loaded above this ...
constexpr double kLiftForceN = 20.0;     // ... unloaded below this (hysteresis)
constexpr double kCopMinForceN = 20.0;   // CoP undefined below (NaN, as a mat)
constexpr double kStallTimeS = 4.0;
constexpr double kDebounceS = 0.03;      // a strike must persist this long
// An unloading shorter than this is a heel bounce, not a toe-off (gait/'s
// force-mat events merge swings shorter than 0.15 s the same way).
constexpr double kLiftDebounceS = 0.12;
constexpr std::uint64_t kDeviceSeedSalt = 0x9E3779B97F4A7C15ull;

// The belt deflection as the lab reads it: low-passed at the gait
// pipeline's 5 Hz cut-off (gait/pipeline.h), so the peak is the load's, not
// a heel-strike transient's.
constexpr double kDeflectionCutoffHz = 5.0;

struct FootContactSum {
  double fz_n = 0.0, moment_x = 0.0, moment_y = 0.0;
  double other_belt_fz_n = 0.0;  // on the other side's belt
};

int Id(const mjModel* m, mjtObj type, const char* name) {
  const int id = mj_name2id(m, type, name);
  if (id < 0) throw std::runtime_error(std::string("walker model lacks ") + name);
  return id;
}

}  // namespace

SimulationResult Simulate(const SimulationConfig& config, const ProgressCallback& progress) {
  std::string error;
  if (!config.Validate(&error)) throw std::invalid_argument("SimulationConfig: " + error);

  WalkerGeometry geom = MakeWalkerGeometry(config.subject.mass_kg, config.subject.leg_length_m);
  geom.toe_out_rad = config.walking.toe_out_rad;
  TerrainSpec terrain;
  terrain.k_left_n_per_m = config.k_left_n_per_m;
  terrain.k_right_n_per_m = config.k_right_n_per_m;
  terrain.belt_mass_kg = config.belt_mass_kg;
  terrain.belt_damping_n_s_per_m = config.belt_damping_n_s_per_m;
  const ModelPtr model = CompileMjcf(BuildWalkerMjcf(geom, terrain));
  const mjModel* m = model.get();
  DataPtr data(mj_makeData(m));
  mjData* d = data.get();

  WalkingOptions walking = config.walking;
  walking.speed_m_per_s = config.speed_m_per_s;
  WalkingController walker(m, geom, walking, config.seed);
  const controllers::ControllerMode mode = config.controller == datasets::ControllerKind::kAdmittance
                                               ? controllers::ControllerMode::kAdmittance
                                               : controllers::ControllerMode::kTibia;
  ProsthesisDevice device(config.MakeParameterBlock(), mode, config.device,
                          config.seed ^ kDeviceSeedSalt);

  const int pelvis = Id(m, mjOBJ_BODY, "pelvis");
  const int feet_body[2] = {Id(m, mjOBJ_BODY, "l_foot"), Id(m, mjOBJ_BODY, "r_foot")};
  const int l_shank = Id(m, mjOBJ_BODY, "l_shank");
  const int root_vadr = m->jnt_dofadr[Id(m, mjOBJ_JOINT, "root")];
  const int l_ankle_jnt = Id(m, mjOBJ_JOINT, "l_ankle");
  const int l_ankle_q = m->jnt_qposadr[l_ankle_jnt];
  const int l_ankle_v = m->jnt_dofadr[l_ankle_jnt];
  int hip_q[2], knee_q[2], ankle_q[2];
  for (int side = 0; side < 2; ++side) {
    const std::string p = side == 0 ? "l_" : "r_";
    hip_q[side] = m->jnt_qposadr[Id(m, mjOBJ_JOINT, (p + "hip_flex").c_str())];
    knee_q[side] = m->jnt_qposadr[Id(m, mjOBJ_JOINT, (p + "knee").c_str())];
    ankle_q[side] = m->jnt_qposadr[Id(m, mjOBJ_JOINT, (p + "ankle").c_str())];
  }
  const int r_ankle_act = Id(m, mjOBJ_ACTUATOR, "r_ankle");
  const int l_ankle_act = Id(m, mjOBJ_ACTUATOR, "l_ankle");
  const int belt_body[2] = {Id(m, mjOBJ_BODY, "belt_left"), Id(m, mjOBJ_BODY, "belt_right")};
  const int belt_geom[2] = {Id(m, mjOBJ_GEOM, "belt_left"), Id(m, mjOBJ_GEOM, "belt_right")};
  std::array<int, 8> sites{};
  for (size_t i = 0; i < datasets::kMarkerRoles.size(); ++i)
    sites[i] = Id(m, mjOBJ_SITE, datasets::kMarkerRoles[i]);

  walker.SetInitialPose(m, d);
  // Belts start at their static sink under half the weight each.
  const double weight_n = config.subject.mass_kg * 9.81;
  for (int s = 0; s < 2; ++s) {
    const double k = s == 0 ? config.k_left_n_per_m : config.k_right_n_per_m;
    if (std::isfinite(k)) {
      const int jnt = m->body_jntadr[belt_body[s]];
      d->qpos[m->jnt_qposadr[jnt]] = -0.5 * weight_n / k;
    }
  }
  mj_forward(m, d);
  device.Reset(d->qpos[l_ankle_q]);

  SimulationResult result;
  datasets::Session& session = result.session;
  SimulationSummary& summary = result.summary;
  {
    datasets::SessionMeta& meta = session.meta;
    meta.subject = config.subject;
    meta.subject.prosthetic_side = datasets::Side::kLeft;
    meta.controller.kind = config.controller;
    meta.controller.k_d_nm_per_rad = config.k_d_nm_per_rad;
    meta.controller.feedback_gain_k = config.feedback_gain_k;
    meta.controller.b_d_nms_per_rad = config.b_d_nms_per_rad;
    meta.terrain.k_left_n_per_m = config.k_left_n_per_m;
    meta.terrain.k_right_n_per_m = config.k_right_n_per_m;
    meta.speed_m_per_s = config.speed_m_per_s;
    meta.prosthesis_rate_hz = 100.0;
    meta.marker_rate_hz = 100.0;
    meta.cop_rate_hz = 65.0;
    for (const char* role : datasets::kMarkerRoles) meta.marker_map[role] = role;
    meta.source = "simulated";
    std::ostringstream notes;
    notes << "ankletune " << ANKLETUNE_VERSION << " sim: seed " << config.seed << ", "
          << config.strides << " strides after " << config.warmup_strides
          << " warm-up, harness ML damping " << config.harness_damping_n_s_per_m
          << " N s/m, motor bandwidth " << config.device.motor_bandwidth_hz
          << " Hz, controller rate " << config.device.controller_rate_hz << " Hz";
    if (!config.parameter_image_path.empty())
      notes << ", parameter image " << config.parameter_image_path;
    if (config.equilibrium_offset_rad != 0.0)
      notes << ", equilibrium offset " << datasets::units::RadToDeg(config.equilibrium_offset_rad) << " deg";
    meta.notes = notes.str();
    for (const char* role : datasets::kMarkerRoles) {
      datasets::MarkerTrajectory traj;
      traj.name = role;
      session.markers.markers.push_back(traj);
    }
  }

  const double dt = m->opt.timestep;
  FootLoad feet[2];
  bool loaded[2] = {true, false};  // the initial pose stands on the left foot
  double pending_since[2] = {-1.0, -1.0};
  int left_strikes = 0;
  bool recording = false;
  double t0 = 0.0, com_y0 = 0.0;
  long long step = 0, record_step0 = 0;
  double step_time_at_record = 0.0;
  int next_cop = 0;
  double last_left_strike_s = 0.0;
  std::vector<double> left_strike_times;
  double stride_peak_m[2] = {0.0, 0.0};
  ButterworthLowPass deflection_filter[2] = {ButterworthLowPass(kDeflectionCutoffHz, 1.0 / dt),
                                             ButterworthLowPass(kDeflectionCutoffHz, 1.0 / dt)};
  // Deflection is read from the unloaded belt's rest (its own weight's sink
  // tared away, as the lab zeroes the VST before the subject steps on).
  double belt_tare_m[2] = {0.0, 0.0};
  for (int b = 0; b < 2; ++b) {
    const double k = b == 0 ? config.k_left_n_per_m : config.k_right_n_per_m;
    if (std::isfinite(k)) belt_tare_m[b] = config.belt_mass_kg * 9.81 / k;
    deflection_filter[b].Reset(-d->xpos[3 * belt_body[b] + 2] - belt_tare_m[b]);
  }
  std::vector<double> stride_peaks_m[2];
  GaitMonitor monitor(weight_n, dt);
  const double max_time_s =
      (config.warmup_strides + config.strides + 2) * 2.0 * kStallTimeS;

  auto fall = [&](const char* reason) {
    summary.fell = true;
    summary.fall_reason = reason;
    summary.fall_time_s = d->time - t0;
    summary.fell_in_warmup = !recording;
  };
  auto start_recording = [&]() {
    // The device is now fully in charge: faults latched while it was being
    // ramped in (the biological ankle may leave its plausibility range) are
    // acknowledged, as the operator would before a trial.
    device.ClearFaults();
    recording = true;
    t0 = d->time;
    com_y0 = d->subtree_com[3 * pelvis + 1];
    record_step0 = step;
    step_time_at_record = d->time;
  };
  if (config.warmup_strides == 0) start_recording();

  while (!summary.fell && d->time < max_time_s) {
    mj_step1(m, d);
    mj_subtreeVel(m, d);
    walker.Step(m, d, feet);

    // Sagittal tibia rate as the shank's gyro reads it: rotation about the
    // shank's x axis, sign chosen so that forward shank rotation is negative
    // (the tibia controller's phase puts heel strike at the tibia's extreme).
    const double* w_shank = d->cvel + 6 * l_shank;
    const double* rs = d->xmat + 9 * l_shank;
    const double gyro = -(w_shank[0] * rs[0] + w_shank[1] * rs[3] + w_shank[2] * rs[6]);
    const double moment_nm = device.Step(dt, d->qpos[l_ankle_q], gyro);
    // The device takes over from the biological ankle model over the warm-up
    // (its phase estimator needs a few strides of tibia motion); recorded
    // strides are all prosthesis.
    const double share = recording ? 1.0
                                   : std::clamp((left_strikes - 1.0) / std::max(1.0,
                                                config.warmup_strides - 1.0), 0.0, 1.0);
    // Plantarflexion moment on a dorsiflexion-positive joint.
    d->ctrl[l_ankle_act] = -share * moment_nm + (1.0 - share) * walker.left_bio_ankle_nm();

    // Harness: lateral damping of the trunk and a torsional spring-damper
    // about the vertical, never vertical support (see README.md).
    double* f = d->xfrc_applied + 6 * pelvis;
    f[0] = -config.harness_damping_n_s_per_m * d->subtree_linvel[3 * pelvis] -
           config.harness_centering_n_per_m * d->subtree_com[3 * pelvis];
    f[1] = -config.harness_ap_damping_n_s_per_m *
           (d->subtree_linvel[3 * pelvis + 1] - config.speed_m_per_s);
    {
      const double* rp = d->xmat + 9 * pelvis;
      const double yaw = std::atan2(-rp[1], rp[4]);
      const double* wl = d->qvel + root_vadr + 3;  // pelvis frame
      const double wz = rp[6] * wl[0] + rp[7] * wl[1] + rp[8] * wl[2];
      f[5] = -config.harness_yaw_stiffness_nm_per_rad * yaw -
             config.harness_yaw_damping_nms_per_rad * wz;
    }

    mj_step2(m, d);
    ++step;

    // Contact loads (consistent with the positions of this step's solve).
    FootContactSum sum[2];
    bool other_contact = false;
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      const int b1 = m->geom_bodyid[c.geom1], b2 = m->geom_bodyid[c.geom2];
      const bool belt = c.geom1 == belt_geom[0] || c.geom1 == belt_geom[1] ||
                        c.geom2 == belt_geom[0] || c.geom2 == belt_geom[1];
      int foot = -1;
      if (b1 == feet_body[0] || b2 == feet_body[0]) foot = 0;
      if (b1 == feet_body[1] || b2 == feet_body[1]) foot = 1;
      if (foot < 0 || !belt) {
        other_contact = true;
        continue;
      }
      mjtNum fc[6];
      mj_contactForce(m, d, i, fc);
      // Contact frame rows: normal (from geom1 to geom2), tangents, in the
      // world; the force acts on geom2 along them, on geom1 against them.
      const double sign = m->geom_bodyid[c.geom1] == feet_body[foot] ? -1.0 : 1.0;
      const double fz = sign * (fc[0] * c.frame[2] + fc[1] * c.frame[5] + fc[2] * c.frame[8]);
      sum[foot].fz_n += fz;
      if (c.geom1 != belt_geom[foot] && c.geom2 != belt_geom[foot]) sum[foot].other_belt_fz_n += fz;
      sum[foot].moment_x += fz * c.pos[0];
      sum[foot].moment_y += fz * c.pos[1];
    }
    for (int s = 0; s < 2; ++s) {
      feet[s].force_n = sum[s].fz_n;
      if (sum[s].fz_n > 1e-6) {
        feet[s].cop_x_m = sum[s].moment_x / sum[s].fz_n;
        feet[s].cop_y_m = sum[s].moment_y / sum[s].fz_n;
      }
    }

    // True gait events from the foot loads; a change of state must persist
    // kDebounceS (contact forces chatter at heel contact), and the event is
    // dated when the threshold was first crossed.
    for (int s = 0; s < 2; ++s) {
      const datasets::Side side = s == 0 ? datasets::Side::kLeft : datasets::Side::kRight;
      const bool crossing = loaded[s] ? feet[s].force_n < kLiftForceN
                                      : feet[s].force_n > kStrikeForceN;
      if (!crossing) {
        pending_since[s] = -1.0;
        continue;
      }
      if (pending_since[s] < 0.0) pending_since[s] = d->time;
      if (d->time - pending_since[s] < (loaded[s] ? kLiftDebounceS : kDebounceS)) continue;
      const double event_time = pending_since[s];
      pending_since[s] = -1.0;
      loaded[s] = !loaded[s];
      if (!loaded[s]) {
        if (recording)
          session.recorded_events.push_back({event_time - t0, side, datasets::EventKind::kToeOff});
        continue;
      }
      if (recording)
        session.recorded_events.push_back({event_time - t0, side, datasets::EventKind::kFootStrike});
      if (s != 0) continue;
      ++left_strikes;
      last_left_strike_s = event_time;
      if (!recording && left_strikes >= config.warmup_strides) {
        start_recording();
        t0 = event_time;
        session.recorded_events.push_back({0.0, side, datasets::EventKind::kFootStrike});
      }
      if (recording) {
        left_strike_times.push_back(event_time - t0);
        // Each stride's deepest sink of each belt (the first strike opens
        // the first stride).
        if (left_strike_times.size() > 1) {
          for (int b = 0; b < 2; ++b) stride_peaks_m[b].push_back(stride_peak_m[b]);
        }
        stride_peak_m[0] = stride_peak_m[1] = 0.0;
        if (progress) progress(static_cast<int>(left_strike_times.size()) - 1, config.strides);
      }
    }

    // Falls.
    const double* com = d->subtree_com + 3 * pelvis;
    const double* rp = d->xmat + 9 * pelvis;
    const double ground_z = 0.5 * (d->xpos[3 * belt_body[0] + 2] + d->xpos[3 * belt_body[1] + 2]);
    const double* lf = d->xpos + 3 * feet_body[0];
    const double* rf = d->xpos + 3 * feet_body[1];
    const double reach = std::min(std::hypot(com[0] - lf[0], com[1] - lf[1]),
                                  std::hypot(com[0] - rf[0], com[1] - rf[1]));
    if (d->xpos[3 * pelvis + 2] - ground_z < 0.6 * config.subject.leg_length_m) {
      fall("pelvis height");
    } else if (rp[8] < std::cos(0.8)) {
      fall("trunk tilt");
    } else if (other_contact) {
      fall("non-foot contact");
    } else if (reach > 0.6 * config.subject.leg_length_m) {
      fall("CoM outside the base of support");
    } else if (std::abs(com[0]) > 0.45) {
      fall("walked off the belts");
    } else if (d->time - last_left_strike_s > kStallTimeS) {
      fall("no foot strike for 4 s");
    }

    if (!recording) continue;
    // Recorded clocks from integer step counts (the integrator's summed
    // d->time drifts by rounding steps from the sample grid); the clock's
    // zero, the opening strike, lies `offset` steps before the first one.
    const long long k = step - record_step0;
    const long long offset = std::llround((step_time_at_record - t0) / dt);
    const double t = static_cast<double>(k + offset) * dt;
    const double y_shift = -config.speed_m_per_s * t;  // treadmill frame
    for (int s = 0; s < 2; ++s) {
      const double deflection = -d->xpos[3 * belt_body[s] + 2] - belt_tare_m[s];
      double& peak = s == 0 ? summary.max_deflection_left_m : summary.max_deflection_right_m;
      peak = std::max(peak, deflection);
      stride_peak_m[s] = std::max(stride_peak_m[s], deflection_filter[s].Step(deflection));
    }
    summary.peak_motor_power_w = std::max(summary.peak_motor_power_w, device.last().motor_power_w);
    {
      const double own_n[2] = {sum[0].fz_n - sum[0].other_belt_fz_n, sum[1].fz_n - sum[1].other_belt_fz_n};
      const double other_n[2] = {sum[0].other_belt_fz_n, sum[1].other_belt_fz_n};
      monitor.Add(t, own_n, other_n, device.last().spring_moment_nm, d->qvel[l_ankle_v],
                  device.last().gait_percent, com[2]);
      JointSample joints;
      for (int side = 0; side < 2; ++side) {
        joints.hip_rad[side] = d->qpos[hip_q[side]];
        joints.knee_rad[side] = d->qpos[knee_q[side]];
        joints.ankle_rad[side] = d->qpos[ankle_q[side]];
      }
      joints.ankle_moment_nm[0] = device.last().spring_moment_nm;
      joints.ankle_moment_nm[1] = -d->ctrl[r_ankle_act];
      monitor.AddJoints(joints);
    }
    if (k % 10 == 0) {  // 100 Hz
      const DeviceSample& ds = device.last();
      session.prosthesis.time_s.push_back(t);
      session.prosthesis.ankle_angle_rad.push_back(ds.ankle_angle_rad);
      session.prosthesis.motor_position_m.push_back(ds.motor_position_m);
      session.prosthesis.ankle_moment_nm.push_back(ds.ankle_moment_nm);
      session.prosthesis.tibia_gyro_rad_per_s.push_back(ds.tibia_gyro_rad_per_s);
      session.markers.time_s.push_back(t);
      for (size_t i = 0; i < sites.size(); ++i) {
        const double* p = d->site_xpos + 3 * sites[i];
        session.markers.markers[i].position_m.push_back({p[0], p[1] + y_shift, p[2]});
      }
    }
    if (t + 1e-9 >= next_cop / 65.0) {  // 65 Hz force mat
      session.cop.time_s.push_back(next_cop / 65.0);
      for (int s = 0; s < 2; ++s) {
        datasets::FootCop& fc = s == 0 ? session.cop.left : session.cop.right;
        const bool on = feet[s].force_n > kCopMinForceN;
        fc.cop_ml_m.push_back(on ? feet[s].cop_x_m : datasets::kNaN);
        fc.cop_ap_m.push_back(on ? feet[s].cop_y_m + y_shift : datasets::kNaN);
        fc.force_vt_n.push_back(std::max(0.0, feet[s].force_n));
      }
      ++next_cop;
    }
    if (static_cast<int>(left_strike_times.size()) > config.strides) break;
  }
  if (!summary.fell && static_cast<int>(left_strike_times.size()) <= config.strides) {
    fall("time limit without completing the strides");
  }

  summary.strides = std::max(0, static_cast<int>(left_strike_times.size()) - 1);
  summary.duration_s = recording ? d->time - t0 : 0.0;
  summary.simulated_time_s = d->time;
  if (recording && summary.duration_s > 0.0)
    summary.mean_speed_m_per_s = (d->subtree_com[3 * pelvis + 1] - com_y0) / summary.duration_s;
  if (summary.strides > 0)
    summary.mean_stride_time_s =
        (left_strike_times.back() - left_strike_times.front()) / summary.strides;
  summary.device_faults = device.faults();
  summary.checks = monitor.Evaluate(session.recorded_events);
  for (int b = 0; b < 2; ++b) {
    if (stride_peaks_m[b].empty()) continue;
    double sum_m = 0.0;
    for (double v : stride_peaks_m[b]) sum_m += v;
    (b == 0 ? summary.peak_deflection_left_m : summary.peak_deflection_right_m) =
        sum_m / static_cast<double>(stride_peaks_m[b].size());
  }
  return result;
}

}  // namespace ankletune::sim
