// Synthetic bench calibration sweeps with a known ground-truth moment surface
// (the test input of ident/'s LUT fit, issue 4).
//
// The bench drives the ankle slowly back and forth across its angle range
// (a triangle wave) while the motor runs a faster triangle wave in position;
// the load cell reads
//     M = truth(x, q) ± gap/2 + N(0, sigma^2) [+ ±outlier_magnitude]
// with +gap/2 on the loading branch (motor moving to larger x, dx/dt > 0)
// and -gap/2 on unloading (hysteresis), and a settable fraction of gross
// outliers (slips, cable snags). Coverage is uneven on purpose: the motor
// travel shrinks toward the angle extremes, by the factor
//     1 - coverage_unevenness * qn^2   (qn = angle normalised to [-1, 1]),
// so the corners of the (x, q) rectangle get no data.
//
// The truth is passed in (ident/ tests pass controllers::SeaAnkleMoment of
// the project's one SeaGeometry), so datasets/ stays free of controllers/.
// Everything is seeded: the same options give the same sweep bit for bit.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "datasets/sweep.h"

namespace ankletune::datasets::synth {

using MomentSurface = std::function<double(double motor_position_m, double ankle_angle_rad)>;

struct SweepGeneratorOptions {
  size_t n_samples = 20000;
  double sample_rate_hz = 500.0;
  double motor_min_m = -0.006;
  double motor_max_m = 0.010;
  double angle_min_rad = -0.3490658503988659;  // -20 deg
  double angle_max_rad = 0.2617993877991494;   // +15 deg
  double angle_sweeps = 2.0;          // full back-and-forth angle periods per sweep
  double motor_cycles_per_angle_sweep = 61.8034;  // irrational-ish: no lattice
  double noise_sigma_nm = 0.5;
  double outlier_fraction = 0.03;
  double outlier_magnitude_nm = 20.0;
  double hysteresis_gap_nm = 0.0;     // loading minus unloading moment
  double coverage_unevenness = 0.5;   // 0: full rectangle; < 1 keeps some travel
  bool label_branches = true;         // false: branch column kUnknown
  uint64_t seed = 1;

  bool IsValid(std::string* error) const;
};

// Throws InputError when the options are invalid (message names the field).
CalibrationSweep GenerateSweep(const MomentSurface& truth, const SweepGeneratorOptions& options);

}  // namespace ankletune::datasets::synth
