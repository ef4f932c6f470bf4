// The simulation config of one controller x terrain cell as the sim/
// examples name it ("TC", "AC10".."AC20" x "rigid", "63", "25" kN/m), with
// the walker options their flags switch on (examples/README.md).
#pragma once

#include <cstdint>
#include <cstdlib>
#include <string>

#include "sim/simulate.h"

namespace ankletune::examples {

struct Cell {
  std::string controller;
  std::string terrain;
};

struct CellFlags {
  bool healthy = false;         // the healthy reference on the walker's phase map
  bool pre_swing = false;       // kPersonPreSwing* (with terminal_swing: kPersonLikePreSwing*)
  bool terminal_swing = false;  // kPersonTerminalSwingKneeRad
  bool own_belt = false;        // each foot on its own belt (WithOwnBeltLanes)
};

inline sim::SimulationConfig MakeCellConfig(const Cell& cell, int strides, std::uint64_t seed,
                                            const CellFlags& flags) {
  sim::SimulationConfig config;
  if (flags.healthy) config.calibration.reference = sim::GaitReference::kHealthyPhaseMapped;
  if (flags.pre_swing) {
    config.walking.pre_swing_knee_rad =
        flags.terminal_swing ? sim::kPersonLikePreSwingKneeRad : sim::kPersonPreSwingKneeRad;
    config.walking.pre_swing_knee_kp =
        flags.terminal_swing ? sim::kPersonLikePreSwingKneeKp : sim::kPersonPreSwingKneeKp;
  }
  if (flags.terminal_swing) config.walking.terminal_swing_knee_rad = sim::kPersonTerminalSwingKneeRad;
  if (flags.own_belt) config.walking = sim::WithOwnBeltLanes(config.walking);
  config.strides = strides;
  config.seed = seed;
  if (cell.controller != "TC") {
    config.controller = datasets::ControllerKind::kAdmittance;
    config.k_d_nm_per_rad = std::atof(cell.controller.c_str() + 2) * 57.29577951308232;
  }
  if (cell.terrain != "rigid")
    config.k_left_n_per_m = config.k_right_n_per_m = std::atof(cell.terrain.c_str()) * 1e3;
  return config;
}

}  // namespace ankletune::examples
