// Per-stance and per-stride gait checks (see gait_monitor.h).
#include "sim/gait_monitor.h"

#include <algorithm>
#include <cmath>

#include "sim/butterworth_lowpass.h"

namespace ankletune::sim {
namespace {

constexpr double kLoadedShare = 0.05;    // of body weight
constexpr double kUnloadedMinS = 0.03;   // debounce of an unloading
constexpr double kForceCutoffHz = 5.0;

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

// The mean over strides (consecutive strikes) of value(i) resampled
// linearly to kSamples points from strike to strike; with `bins`, each point
// is instead the mean of value(i) over its 1 % of the stride (half a percent
// either side, inside the stride), so a power that oscillates within a
// percent counts with its mean rather than with one sample of it.
template <typename F>
std::vector<double> MeanCurve(const std::vector<double>& strikes, double first_time_s,
                              double dt_s, long n, F value, bool bins = false) {
  constexpr int kN = StrideCurves::kSamples;
  std::vector<double> mean(kN, 0.0);
  int strides = 0;
  for (size_t k = 0; k + 1 < strikes.size(); ++k) {
    const double a = (strikes[k] - first_time_s) / dt_s, b = (strikes[k + 1] - first_time_s) / dt_s;
    if (a < 0.0 || b > static_cast<double>(n - 1)) continue;
    const double step = (b - a) / (kN - 1);
    for (int j = 0; j < kN; ++j) {
      if (bins) {
        const long lo = static_cast<long>(std::ceil(std::max(a, a + step * (j - 0.5))));
        const long hi = static_cast<long>(std::ceil(std::min(b, a + step * (j + 0.5))));
        double sum = 0.0;
        for (long i = lo; i < hi; ++i) sum += value(i);
        mean[j] += hi > lo ? sum / static_cast<double>(hi - lo) : value(std::min(lo, n - 1));
        continue;
      }
      const double x = a + (b - a) * j / (kN - 1);
      const long i = std::min(static_cast<long>(x), n - 2);
      const double w = x - static_cast<double>(i);
      mean[j] += (1.0 - w) * value(i) + w * value(i + 1);
    }
    ++strides;
  }
  if (strides == 0) return {};
  for (double& v : mean) v /= strides;
  return mean;
}

}  // namespace

void GaitMonitor::Add(double time_s, const double own_belt_n[2], const double other_belt_n[2],
                      double ankle_moment_nm, double ankle_rate_rad_per_s, double gait_percent,
                      double com_z_m) {
  if (power_w_.empty()) first_time_s_ = time_s;
  for (int s = 0; s < 2; ++s) {
    force_n_[s].push_back(own_belt_n[s] + other_belt_n[s]);
    other_n_[s].push_back(other_belt_n[s]);
  }
  power_w_.push_back(-ankle_moment_nm * ankle_rate_rad_per_s);
  gait_percent_.push_back(gait_percent);
  com_z_m_.push_back(com_z_m);
}

GaitChecks GaitMonitor::Evaluate(const std::vector<datasets::GaitEvent>& events) const {
  GaitChecks out;
  const long n = static_cast<long>(power_w_.size());
  auto index = [&](double t) { return std::clamp(static_cast<long>(std::lround((t - first_time_s_) / dt_s_)), 0L, n - 1); };
  const double loaded_n = kLoadedShare * weight_n_;
  std::vector<double> first[2], valley[2], second[2];
  std::vector<double> left_strikes, left_offs;
  std::vector<double> filtered[2];
  for (int s = 0; s < 2; ++s) {
    if (n == 0) break;
    filtered[s] = FilterZeroPhase(force_n_[s], kForceCutoffHz, 1.0 / dt_s_);
    const std::vector<double>& f = filtered[s];
    const datasets::Side side = s == 0 ? datasets::Side::kLeft : datasets::Side::kRight;
    std::vector<double> strikes, offs;
    for (const datasets::GaitEvent& e : events) {
      if (e.side != side) continue;
      (e.kind == datasets::EventKind::kFootStrike ? strikes : offs).push_back(e.time_s);
    }
    if (s == 0) {
      left_strikes = strikes;
      left_offs = offs;
    }
    for (double fs : strikes) {
      const auto to = std::upper_bound(offs.begin(), offs.end(), fs);
      if (to == offs.end()) break;
      StanceRecord r;
      r.side = s;
      r.strike_s = fs;
      r.toe_off_s = *to;
      const long a = index(fs), b = index(*to);
      if (b - a < 10) continue;
      long below = 0;
      const long mid = (a + b) / 2;
      long i_first = a, i_second = b;
      for (long i = a; i <= b; ++i) {
        below = force_n_[s][i] < loaded_n ? below + 1 : 0;
        if (static_cast<double>(below) * dt_s_ >= kUnloadedMinS) r.unloaded = true;
        if (other_n_[s][i] > loaded_n) r.crossed_lane = true;
        r.max_bw = std::max(r.max_bw, f[i] / weight_n_);
        if (i <= mid && f[i] > f[i_first]) i_first = i;
        if (i >= mid && f[i] > f[i_second]) i_second = i;
      }
      if (f[mid] > f[i_second]) i_second = mid;
      double lowest = f[i_first];
      for (long i = i_first; i <= i_second; ++i) lowest = std::min(lowest, f[i]);
      r.first_peak_bw = f[i_first] / weight_n_;
      r.second_peak_bw = f[i_second] / weight_n_;
      r.valley_bw = lowest / weight_n_;
      out.unloaded_stances += r.unloaded ? 1 : 0;
      out.crossing_stances += r.crossed_lane ? 1 : 0;
      first[s].push_back(r.first_peak_bw);
      valley[s].push_back(r.valley_bw);
      second[s].push_back(r.second_peak_bw);
      out.stances.push_back(r);
    }
  }
  std::vector<double> work, positive, negative, share, power, percent, excursion, stance_percent;
  double map_c[20] = {}, map_s[20] = {};
  for (size_t k = 0; k + 1 < left_strikes.size(); ++k) {
    StrideRecord r;
    r.strike_s = left_strikes[k];
    const long a = index(left_strikes[k]), b = index(left_strikes[k + 1]);
    double zmin = com_z_m_[a], zmax = com_z_m_[a];
    double stance_positive_j = 0.0;  // while the foot carries load
    for (long i = a; i < b; ++i) {
      r.net_ankle_work_j += power_w_[i] * dt_s_;
      (power_w_[i] > 0.0 ? r.positive_ankle_work_j : r.negative_ankle_work_j) += power_w_[i] * dt_s_;
      const double load_n = force_n_[0][i] + force_n_[1][i];
      if (power_w_[i] > 0.0 && force_n_[0][i] > 0.0) {
        r.push_off_load_share += power_w_[i] * dt_s_ * force_n_[0][i] / load_n;
        stance_positive_j += power_w_[i] * dt_s_;
      }
      r.peak_ankle_power_w = std::max(r.peak_ankle_power_w, power_w_[i]);
      zmin = std::min(zmin, com_z_m_[i]);
      zmax = std::max(zmax, com_z_m_[i]);
    }
    r.com_excursion_m = zmax - zmin;
    if (stance_positive_j > 0.0) r.push_off_load_share /= stance_positive_j;
    const auto to = std::upper_bound(left_offs.begin(), left_offs.end(), left_strikes[k]);
    r.toe_off_gait_percent = to != left_offs.end() ? gait_percent_[index(*to)] : std::nan("");
    if (to != left_offs.end() && *to < left_strikes[k + 1])
      stance_percent.push_back(100.0 * (*to - left_strikes[k]) / (left_strikes[k + 1] - left_strikes[k]));
    for (int j = 0; j < 20; ++j) {
      const double p = gait_percent_[a + (b - a) * j / 20] * (2.0 * 3.14159265358979323846 / 100.0);
      map_c[j] += std::cos(p);
      map_s[j] += std::sin(p);
    }
    work.push_back(r.net_ankle_work_j);
    positive.push_back(r.positive_ankle_work_j);
    negative.push_back(r.negative_ankle_work_j);
    if (r.push_off_load_share > 0.0) share.push_back(r.push_off_load_share);
    power.push_back(r.peak_ankle_power_w);
    if (std::isfinite(r.toe_off_gait_percent)) percent.push_back(r.toe_off_gait_percent);
    excursion.push_back(r.com_excursion_m);
    out.strides.push_back(r);
  }
  out.mean_net_ankle_work_j = Mean(work);
  out.mean_positive_ankle_work_j = Mean(positive);
  out.mean_negative_ankle_work_j = Mean(negative);
  out.mean_push_off_load_share = Mean(share);
  out.mean_peak_ankle_power_w = Mean(power);
  out.mean_toe_off_gait_percent = Mean(percent);
  out.mean_com_excursion_m = Mean(excursion);
  out.mean_stance_percent = Mean(stance_percent);
  for (int j = 0; j < 20; ++j) {
    double p = std::atan2(map_s[j], map_c[j]) * (100.0 / (2.0 * 3.14159265358979323846));
    out.tc_percent_at_stride_percent[j] = p < 0.0 ? p + 100.0 : p;
  }
  std::vector<double> all_first, all_valley, all_second;
  for (int s = 0; s < 2; ++s) {
    all_first.insert(all_first.end(), first[s].begin(), first[s].end());
    all_valley.insert(all_valley.end(), valley[s].begin(), valley[s].end());
    all_second.insert(all_second.end(), second[s].begin(), second[s].end());
  }
  if (n > 0 && joints_.size() == power_w_.size()) {
    std::vector<double> strikes[2];
    for (const datasets::GaitEvent& e : events) {
      if (e.kind == datasets::EventKind::kFootStrike) strikes[e.side == datasets::Side::kLeft ? 0 : 1].push_back(e.time_s);
    }
    StrideCurves& c = out.curves;
    for (int s = 0; s < 2; ++s) {
      const auto& st = strikes[s];
      c.hip_rad[s] = MeanCurve(st, first_time_s_, dt_s_, n, [&](long i) { return joints_[i].hip_rad[s]; });
      c.knee_rad[s] = MeanCurve(st, first_time_s_, dt_s_, n, [&](long i) { return joints_[i].knee_rad[s]; });
      c.ankle_rad[s] = MeanCurve(st, first_time_s_, dt_s_, n, [&](long i) { return joints_[i].ankle_rad[s]; });
      c.ankle_moment_nm[s] =
          MeanCurve(st, first_time_s_, dt_s_, n, [&](long i) { return joints_[i].ankle_moment_nm[s]; });
      c.grf_n[s] = MeanCurve(st, first_time_s_, dt_s_, n, [&](long i) { return filtered[s][i]; });
    }
    c.com_z_m = MeanCurve(strikes[0], first_time_s_, dt_s_, n, [&](long i) { return com_z_m_[i]; });
    c.ankle_power_w =
        MeanCurve(strikes[0], first_time_s_, dt_s_, n, [&](long i) { return power_w_[i]; }, /*bins=*/true);
    const double com_mean = Mean(c.com_z_m);
    for (double& v : c.com_z_m) v -= com_mean;
  }
  out.mean_first_peak_bw = Mean(all_first);
  out.mean_valley_bw = Mean(all_valley);
  out.mean_second_peak_bw = Mean(all_second);
  return out;
}

}  // namespace ankletune::sim
