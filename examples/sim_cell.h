// The simulation config of one controller x terrain cell as the sim/
// examples name it ("TC", "AC10".."AC20" x "rigid", "63", "25" kN/m), with
// the walker options their flags switch on (examples/README.md).
#pragma once

#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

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

// The command line the sim/ examples share: [strides] [seed] [--flag ...]
// [CONTROLLER:TERRAIN ...], the four CellFlags plus the program's own
// `extra` flags; no cell means all 12 when `all_by_default`, else none. Every cell's configuration is
// validated here, so a bad argument is named before anything runs; false
// after printing why to stderr (prefixed with `program`).
struct CellArgs {
  int strides = 200;
  std::uint64_t seed = 1;
  CellFlags flags;
  std::vector<Cell> cells;
};

inline bool ParseCellArgs(int argc, char** argv, const char* program,
                          const std::vector<std::pair<const char*, bool*>>& extra, bool all_by_default,
                          CellArgs* out) {
  auto integer = [&](int i, const char* what, unsigned long long* value) {
    errno = 0;
    char* end = nullptr;
    *value = std::strtoull(argv[i], &end, 10);
    if (argv[i][0] == '-' || end == argv[i] || *end != '\0' || errno != 0) {
      std::fprintf(stderr, "%s: %s '%s' is not a whole number\n", program, what, argv[i]);
      return false;
    }
    return true;
  };
  unsigned long long value = 0;
  if (argc > 1) {
    if (!integer(1, "strides", &value)) return false;
    out->strides = value > 100000 ? 100000 : static_cast<int>(value);
  }
  if (argc > 2) {
    if (!integer(2, "seed", &value)) return false;
    out->seed = value;
  }
  std::vector<std::pair<const char*, bool*>> flags = {{"--healthy", &out->flags.healthy},
                                                      {"--pre-swing", &out->flags.pre_swing},
                                                      {"--terminal-swing", &out->flags.terminal_swing},
                                                      {"--own-belt", &out->flags.own_belt}};
  flags.insert(flags.end(), extra.begin(), extra.end());
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    bool* flag = nullptr;
    for (const auto& f : flags) {
      if (arg == f.first) flag = f.second;
    }
    if (flag) {
      *flag = true;
      continue;
    }
    const auto colon = arg.find(':');
    const std::string controller = arg.substr(0, colon);
    const bool ac = controller.size() > 2 && controller.compare(0, 2, "AC") == 0 &&
                    controller.find_first_not_of("0123456789.", 2) == std::string::npos;
    if (colon == std::string::npos || (controller != "TC" && !ac)) {
      std::fprintf(stderr, "%s: '%s' is neither a flag nor a cell CONTROLLER:TERRAIN (TC or ACn, n in N·m/deg)\n",
                   program, arg.c_str());
      return false;
    }
    const std::string terrain = arg.substr(colon + 1);
    char* end = nullptr;
    if (terrain != "rigid" && (terrain.empty() || (std::strtod(terrain.c_str(), &end), *end != '\0'))) {
      std::fprintf(stderr, "%s: cell '%s': terrain '%s' is neither \"rigid\" nor a stiffness in kN/m\n", program,
                   arg.c_str(), terrain.c_str());
      return false;
    }
    out->cells.push_back({controller, terrain});
  }
  if (out->cells.empty() && all_by_default) {
    for (const char* terrain : {"rigid", "63", "25"})
      for (const char* controller : {"TC", "AC10", "AC15", "AC20"}) out->cells.push_back({controller, terrain});
  }
  for (const Cell& cell : out->cells) {
    std::string error;
    if (!MakeCellConfig(cell, out->strides, out->seed, out->flags).Validate(&error)) {
      std::fprintf(stderr, "%s: cell %s:%s: %s\n", program, cell.controller.c_str(), cell.terrain.c_str(),
                   error.c_str());
      return false;
    }
  }
  return true;
}

}  // namespace ankletune::examples
