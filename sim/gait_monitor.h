// Per-stance and per-stride checks of the simulated gait, from the true
// contact loads and the prosthesis' true ankle state (what a lab reads from
// its force plates and a device log, without the recording rates):
// - loading: a stance (foot strike to toe-off of the debounced events) is
//   unloaded if its vertical force stays below 5 % of body weight for 30 ms
//   or more between strike and toe-off (a heel bounce);
// - vertical GRF shape on the force low-passed at 5 Hz (2nd-order
//   Butterworth run forward and backward, zero phase, as gait labs filter
//   force plates): impact / first peak (maximum over the first half of the
//   stance), valley (minimum between the two peaks) and second peak
//   (maximum over the second half), in body weights;
// - lanes: a stance crosses if the foot carries more than 5 % of body
//   weight on the other side's belt at any time;
// - prosthetic ankle (left) per stride, left strike to left strike: net
//   work W = integral of P dt with the joint power P = M (-dq/dt) (M the
//   plantarflexion moment, q dorsiflexion positive), and the peak of P;
//   the tibia controller's gait percent at the left toe-off;
// - CoM vertical excursion per stride (maximum minus minimum height).
#pragma once

#include <vector>

#include "datasets/session.h"

namespace ankletune::sim {

struct StanceRecord {
  int side = 0;              // 0 left (prosthesis), 1 right
  double strike_s = 0.0;     // recording time
  double toe_off_s = 0.0;
  bool unloaded = false;     // a >= 30 ms interval below 5 % BW inside
  bool crossed_lane = false; // loaded the other belt
  double first_peak_bw = 0.0;
  double valley_bw = 0.0;
  double second_peak_bw = 0.0;
  double max_bw = 0.0;       // over the whole stance, 5 Hz
};

struct StrideRecord {
  double strike_s = 0.0;
  double net_ankle_work_j = 0.0;
  double positive_ankle_work_j = 0.0;  // integral of max(P, 0) dt
  double negative_ankle_work_j = 0.0;  // integral of min(P, 0) dt (<= 0)
  // The prosthetic foot's share of both feet's vertical load, weighted by
  // the positive ankle power while the foot carries load: near 1 when the
  // ankle pushes while its foot still carries the body (a vault), lower
  // when the load moves to the other foot as the ankle extends (a person's
  // push-off).
  double push_off_load_share = 0.0;
  double peak_ankle_power_w = 0.0;
  double toe_off_gait_percent = 0.0;  // TC phase estimate at the left toe-off
  double com_excursion_m = 0.0;
};

// Mean stride curves, 101 samples from a foot strike to the next of the
// same foot, per side (0 left, 1 right): joint angles (rad; hip and knee
// flexion positive, ankle dorsiflexion positive), ankle plantarflexion
// moment (N·m), vertical GRF (N, 5 Hz as the checks), CoM height minus its stride mean (m,
// from the left strikes), the prosthetic ankle's joint power P (W, the mean
// of the per-step P, so a vibration's net power shows where the power of the
// mean curves would hide it).
struct StrideCurves {
  static constexpr int kSamples = 101;
  std::vector<double> hip_rad[2], knee_rad[2], ankle_rad[2], ankle_moment_nm[2], grf_n[2];
  std::vector<double> com_z_m;
  std::vector<double> ankle_power_w;
};

// The joint state of one step (both sides).
struct JointSample {
  double hip_rad[2] = {0.0, 0.0};
  double knee_rad[2] = {0.0, 0.0};
  double ankle_rad[2] = {0.0, 0.0};
  double ankle_moment_nm[2] = {0.0, 0.0};  // plantarflexion positive
};

struct GaitChecks {
  std::vector<StanceRecord> stances;
  std::vector<StrideRecord> strides;
  int unloaded_stances = 0;
  int crossing_stances = 0;
  double mean_net_ankle_work_j = 0.0;
  double mean_positive_ankle_work_j = 0.0, mean_negative_ankle_work_j = 0.0;
  double mean_push_off_load_share = 0.0;
  double mean_peak_ankle_power_w = 0.0;
  double mean_toe_off_gait_percent = 0.0;
  double mean_com_excursion_m = 0.0;
  double mean_first_peak_bw = 0.0, mean_valley_bw = 0.0, mean_second_peak_bw = 0.0;
  double mean_stance_percent = 0.0;  // left toe-off, % of the stride's time
  // The TC's gait percent (circular mean over strides) at 0, 5, ..., 95 %
  // of the stride's time from the left strike: its phase map.
  double tc_percent_at_stride_percent[20] = {};
  StrideCurves curves;
};

class GaitMonitor {
 public:
  GaitMonitor(double weight_n, double dt_s) : weight_n_(weight_n), dt_s_(dt_s) {}

  // One simulation step of the recording: each foot's vertical force on its
  // own belt and on the other one, the prosthetic ankle's plantarflexion
  // moment and joint rate, the TC's gait percent, the CoM height.
  void Add(double time_s, const double own_belt_n[2], const double other_belt_n[2], double ankle_moment_nm,
           double ankle_rate_rad_per_s, double gait_percent, double com_z_m);

  // The joints of the same step (call once per Add).
  void AddJoints(const JointSample& joints) { joints_.push_back(joints); }

  // Evaluates the records from the recorded events (same clock as Add's
  // time_s; samples every dt_s).
  GaitChecks Evaluate(const std::vector<datasets::GaitEvent>& events) const;

 private:
  double weight_n_, dt_s_;
  double first_time_s_ = 0.0;
  std::vector<double> force_n_[2], other_n_[2];
  std::vector<double> power_w_, gait_percent_, com_z_m_;
  std::vector<JointSample> joints_;
};

}  // namespace ankletune::sim
