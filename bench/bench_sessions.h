// Sessions shared by the analysis benchmarks (kept in one place so every
// benchmark measures the same data).
#pragma once

#include "datasets/synth/session_generator.h"

namespace ankletune::bench {

// A 200-stride kinematic session from the seeded generator (seed 1).
inline const datasets::Session& Session200() {
  static const datasets::Session session = [] {
    datasets::synth::SessionGeneratorOptions o;
    o.strides = 200;
    o.seed = 1;
    return datasets::synth::GenerateSession(o).session;
  }();
  return session;
}

}  // namespace ankletune::bench
