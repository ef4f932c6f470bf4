// The paper's qualitative findings, checked on the simulated walker: runs
// TC and AC10/15/20 on rigid, 63 and 25 kN/m belts (one seed, 200 strides
// each), analyses each session as `ankletune analyze` does, and prints
// - the prosthetic ankle's quasi-stiffness curve over 20-85 % of stance per
//   controller (the paper, Fig. 5: the AC's curve rises through stance and
//   meets K_d near 60 %), with its slope sign over the window;
// - MOS_ML and MOS_AP per side, and the sign of each AC's effect against
//   the TC per terrain and side (the paper's Results, averages over its
//   subjects: on 63 kN/m the AC widens the prosthetic side's margins and
//   narrows the intact side's; on 25 kN/m it narrows both; the prosthetic
//   side's margins exceed the intact side's).
//
//   sim_findings [strides] [seed] [--own-belt]
//     --own-belt keeps each foot on its own belt (WithOwnBeltLanes)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gait/analysis.h"
#include "ident/quasi_stiffness.h"
#include "sim/simulate.h"

namespace {

using ankletune::sim::SimulationConfig;
using nlohmann::json;

double Number(const json& j, const std::vector<std::string>& path) {
  const json* node = &j;
  for (const std::string& key : path) {
    if (!node->is_object() || !node->contains(key)) return std::nan("");
    node = &(*node)[key];
  }
  return node->is_number() ? node->get<double>() : std::nan("");
}

struct Cell {
  std::string controller, terrain;
  json analysis;
  bool fell = false;
};

json Run(const std::string& controller, const std::string& terrain, int strides, std::uint64_t seed,
         bool own_belt, bool* fell) {
  SimulationConfig config;
  if (own_belt) config.walking = ankletune::sim::WithOwnBeltLanes(config.walking);
  config.strides = strides;
  config.seed = seed;
  if (controller != "TC") {
    config.controller = ankletune::datasets::ControllerKind::kAdmittance;
    config.k_d_nm_per_rad = std::atof(controller.c_str() + 2) * 57.29577951308232;
  }
  if (terrain != "rigid") config.k_left_n_per_m = config.k_right_n_per_m = std::atof(terrain.c_str()) * 1e3;
  const auto result = ankletune::sim::Simulate(config);
  *fell = result.summary.fell;
  if (*fell) return json{};
  ankletune::gait::AnalysisOptions options;
  options.quasi_stiffness = ankletune::ident::MakeQuasiStiffnessEstimator();
  return ankletune::gait::AnalyzeSession(result.session, options);
}

const char* Sign(double delta, double noise) {
  if (!std::isfinite(delta)) return "?";
  if (std::abs(delta) < noise) return "=";
  return delta > 0.0 ? "+" : "-";
}

}  // namespace

int main(int argc, char** argv) {
  const int strides = argc > 1 ? std::atoi(argv[1]) : 200;
  const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1;
  const bool own_belt = argc > 3 && std::string(argv[3]) == "--own-belt";
  const char* terrains[] = {"rigid", "63", "25"};
  const char* controllers[] = {"TC", "AC10", "AC15", "AC20"};
  std::vector<Cell> cells;
  for (const char* t : terrains)
    for (const char* c : controllers) {
      Cell cell{c, t, {}, false};
      cell.analysis = Run(c, t, strides, seed, own_belt, &cell.fell);
      cells.push_back(cell);
    }

  std::printf("Quasi-stiffness of the prosthetic ankle over stance (N·m/deg, seed %llu, %d strides):\n\n",
              static_cast<unsigned long long>(seed), strides);
  const int shown[] = {20, 30, 40, 50, 60, 70, 80, 85};
  std::printf("| cell |");
  for (int p : shown) std::printf(" %d %% |", p);
  std::printf(" 85 %% - 20 %% |\n|---|");
  for (size_t i = 0; i <= sizeof shown / sizeof shown[0]; ++i) std::printf("---|");
  std::printf("\n");
  for (const Cell& cell : cells) {
    std::printf("| %s %s |", cell.controller.c_str(), cell.terrain.c_str());
    if (cell.fell) {
      std::printf(" fell |\n");
      continue;
    }
    double first = std::nan(""), last = std::nan("");
    const json& curve = cell.analysis["quasi_stiffness"]["curve"];
    for (int p : shown) {
      double v = std::nan("");
      for (const json& point : curve)
        if (point["stance_pct"].get<int>() == p && point["value"].is_number()) v = point["value"].get<double>();
      if (p == shown[0]) first = v;
      last = v;
      std::printf(" %.2f |", v);
    }
    std::printf(" %+.2f |\n", last - first);
  }

  std::printf("\nMargins of stability (mm, mean over strides), prosthetic (L) / intact (R):\n\n");
  std::printf("| cell | MOS_ML L / R | MOS_AP L / R | AC - TC: ML L, ML R, AP L, AP R |\n|---|---|---|---|\n");
  for (size_t t = 0; t < 3; ++t) {
    const Cell& tc = cells[4 * t];
    for (size_t c = 0; c < 4; ++c) {
      const Cell& cell = cells[4 * t + c];
      if (cell.fell) {
        std::printf("| %s %s | fell | | |\n", cell.controller.c_str(), cell.terrain.c_str());
        continue;
      }
      double v[4], d[4];
      const char* keys[4][2] = {{"left", "ml_mm"}, {"right", "ml_mm"}, {"left", "ap_mm"}, {"right", "ap_mm"}};
      for (int k = 0; k < 4; ++k) {
        v[k] = Number(cell.analysis, {"mos", keys[k][0], keys[k][1], "mean"});
        d[k] = v[k] - Number(tc.analysis, {"mos", keys[k][0], keys[k][1], "mean"});
      }
      std::printf("| %s %s | %.1f / %.1f | %.1f / %.1f |", cell.controller.c_str(), cell.terrain.c_str(), v[0],
                  v[1], v[2], v[3]);
      if (c == 0) {
        std::printf(" (reference) |\n");
      } else {
        // Differences under 1 mm are read as no effect.
        std::printf(" %s %s %s %s (%+.1f, %+.1f, %+.1f, %+.1f) |\n", Sign(d[0], 1.0), Sign(d[1], 1.0),
                    Sign(d[2], 1.0), Sign(d[3], 1.0), d[0], d[1], d[2], d[3]);
      }
    }
  }
  return 0;
}
