// Synthetic calibration sweeps (see sweep_generator.h).
#include "datasets/synth/sweep_generator.h"

#include <cmath>
#include <random>

#include "datasets/input_error.h"

namespace ankletune::datasets::synth {
namespace {

// Triangle wave in [0, 1] with period 1; rising on the first half.
double Triangle(double phase, bool* rising) {
  const double f = phase - std::floor(phase);
  *rising = f < 0.5;
  return *rising ? 2.0 * f : 2.0 - 2.0 * f;
}

}  // namespace

bool SweepGeneratorOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error != nullptr) *error = m;
    return false;
  };
  if (n_samples < 2) return fail("n_samples must be >= 2");
  if (!(sample_rate_hz > 0.0)) return fail("sample_rate_hz must be > 0");
  if (!(motor_max_m > motor_min_m)) return fail("motor range is empty");
  if (!(angle_max_rad > angle_min_rad)) return fail("angle range is empty");
  if (!(angle_sweeps > 0.0) || !(motor_cycles_per_angle_sweep > 0.0))
    return fail("angle_sweeps and motor_cycles_per_angle_sweep must be > 0");
  if (!(noise_sigma_nm >= 0.0)) return fail("noise_sigma_nm must be >= 0");
  if (!(outlier_fraction >= 0.0 && outlier_fraction <= 1.0))
    return fail("outlier_fraction must be in [0, 1]");
  if (!(outlier_magnitude_nm >= 0.0)) return fail("outlier_magnitude_nm must be >= 0");
  if (!std::isfinite(hysteresis_gap_nm)) return fail("hysteresis_gap_nm must be finite");
  if (!(coverage_unevenness >= 0.0 && coverage_unevenness < 1.0))
    return fail("coverage_unevenness must be in [0, 1)");
  return true;
}

CalibrationSweep GenerateSweep(const MomentSurface& truth, const SweepGeneratorOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw InputError("sweep generator: " + error);
  std::mt19937_64 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  CalibrationSweep s;
  s.source = "synthetic sweep (seed " + std::to_string(o.seed) + ")";
  const size_t n = o.n_samples;
  s.time_s.resize(n);
  s.motor_position_m.resize(n);
  s.ankle_angle_rad.resize(n);
  s.moment_nm.resize(n);
  s.branch.resize(n);
  const double duration_s = static_cast<double>(n) / o.sample_rate_hz;
  const double angle_period_s = duration_s / o.angle_sweeps;
  const double motor_period_s = angle_period_s / o.motor_cycles_per_angle_sweep;
  const double q_mid = 0.5 * (o.angle_min_rad + o.angle_max_rad);
  const double q_half = 0.5 * (o.angle_max_rad - o.angle_min_rad);
  const double x_mid = 0.5 * (o.motor_min_m + o.motor_max_m);
  const double x_half = 0.5 * (o.motor_max_m - o.motor_min_m);
  for (size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) / o.sample_rate_hz;
    bool angle_rising, loading;
    const double qn = 2.0 * Triangle(t / angle_period_s, &angle_rising) - 1.0;  // [-1, 1]
    const double q = q_mid + q_half * qn;
    const double travel = 1.0 - o.coverage_unevenness * qn * qn;
    const double xn = 2.0 * Triangle(t / motor_period_s, &loading) - 1.0;
    const double x = x_mid + x_half * travel * xn;
    double m = truth(x, q) + (loading ? 0.5 : -0.5) * o.hysteresis_gap_nm;
    m += o.noise_sigma_nm * noise(rng);
    if (uniform(rng) < o.outlier_fraction) {
      m += (uniform(rng) < 0.5 ? -1.0 : 1.0) * o.outlier_magnitude_nm;
    }
    s.time_s[k] = t;
    s.motor_position_m[k] = x;
    s.ankle_angle_rad[k] = q;
    s.moment_nm[k] = m;
    s.branch[k] = !o.label_branches ? SweepBranch::kUnknown
                  : loading         ? SweepBranch::kLoading
                                    : SweepBranch::kUnloading;
  }
  return s;
}

}  // namespace ankletune::datasets::synth
