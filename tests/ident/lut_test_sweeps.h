// Synthetic calibration sweeps whose truth is the project's one SEA geometry
// (controllers::SeaAnkleMoment), for the LUT fit tests.
#pragma once

#include "controllers/sea_geometry.h"
#include "datasets/synth/sweep_generator.h"

namespace ankletune::ident::testing {

inline double TruthMoment(double x, double q) {
  static const controllers::SeaGeometry geometry;
  return static_cast<double>(
      controllers::SeaAnkleMoment(geometry, static_cast<float>(x), static_cast<float>(q)));
}

// The acceptance conditions of issue 4: sigma 0.5 N·m, 3 % outliers of
// ±20 N·m, a 1 N·m hysteresis gap, uneven coverage.
inline datasets::synth::SweepGeneratorOptions AcceptanceSweepOptions(size_t n, uint64_t seed) {
  datasets::synth::SweepGeneratorOptions o;
  o.n_samples = n;
  o.noise_sigma_nm = 0.5;
  o.outlier_fraction = 0.03;
  o.outlier_magnitude_nm = 20.0;
  o.hysteresis_gap_nm = 1.0;
  o.coverage_unevenness = 0.5;
  o.seed = seed;
  return o;
}

inline datasets::CalibrationSweep MakeSweep(const datasets::synth::SweepGeneratorOptions& o) {
  return datasets::synth::GenerateSweep(TruthMoment, o);
}

}  // namespace ankletune::ident::testing
