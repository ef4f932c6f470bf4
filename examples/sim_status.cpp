// Runs the simulated walker in each asked cell (controller x terrain, one
// seed) and prints the figures sim/README.md quotes: no fall, speed, stride
// time, belt sink against W/k, unloaded and crossing stances, vertical GRF
// peaks and valley, net prosthetic ankle work (J and J/kg), peak ankle and
// motor power, CoM excursion, the TC's gait percent at toe-off, the mean
// prosthetic ankle angle at toe-off and its minimum over the stride.
//
//   sim_status [strides] [seed] [--healthy] [--pre-swing] [--terminal-swing]
//              [--own-belt] [--curves] [cells...]
//     cells: TC AC10 AC15 AC20 x rigid 63 25, e.g. TC:rigid AC15:25 (default
//     all 12); --healthy runs the healthy gait reference on the walker's
//     phase map (sim/subject_calibration.h) instead of the default one;
//     --pre-swing gives the walker a person's pre-swing knee flexion
//     (sim/walking_controller.h, kPersonPreSwing*); --terminal-swing moves
//     the landing point ahead so the swing knee extends before the strike
//     (kPersonTerminalSwingKneeRad; with --pre-swing, the deeper pre-swing
//     kPersonLikePreSwing*); --own-belt keeps each foot on its own
//     belt (toe-out and coronal placement, WithOwnBeltLanes); --curves prints each
//     cell's mean stride every 5 % (knee, hip, ankle, ankle moment, vertical
//     GRF, TC estimate) and its unloaded stances per side.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include "examples/sim_cell.h"
#include "sim/simulate.h"

namespace {

using ankletune::examples::Cell;
using ankletune::examples::CellFlags;
using ankletune::sim::SimulationConfig;

}  // namespace

int main(int argc, char** argv) {
  bool curves = false;
  ankletune::examples::CellArgs args;
  if (!ankletune::examples::ParseCellArgs(argc, argv, "sim_status", {{"--curves", &curves}}, true, &args)) return 2;
  const int strides = args.strides;
  const std::uint64_t seed = args.seed;
  const std::vector<Cell>& cells = args.cells;
  const CellFlags& cell_flags = args.flags;
  std::printf(
      "| cell | fell | strides | speed m/s | stride s | sink L/R (W/k) | unloaded | > 1.5 BW | crossing | "
      "vGRF peak/valley/peak BW | work J | work J/kg | peak ankle W | peak motor W | CoM mm | "
      "TC %% at toe-off | ankle deg at toe-off / min |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> maps;
  for (const Cell& cell : cells) {
    const SimulationConfig config = ankletune::examples::MakeCellConfig(cell, strides, seed, cell_flags);
    const auto result = ankletune::sim::Simulate(config);
    const auto& s = result.summary;
    const auto& c = s.checks;
    const double weight_n = config.subject.mass_kg * 9.81;
    char sink[64] = "-";
    if (std::isfinite(config.k_left_n_per_m))
      std::snprintf(sink, sizeof sink, "%.2f / %.2f", s.peak_deflection_left_m * config.k_left_n_per_m / weight_n,
                    s.peak_deflection_right_m * config.k_right_n_per_m / weight_n);
    // The prosthetic ankle's mean stride curve at the mean toe-off and its minimum.
    const auto& ankle = c.curves.ankle_rad[0];
    double toe_off_deg = std::nan(""), min_deg = std::nan("");
    if (!ankle.empty()) {
      const auto i = static_cast<size_t>(std::clamp(c.mean_stance_percent, 0.0, 100.0) + 0.5);
      toe_off_deg = ankle[std::min(i, ankle.size() - 1)] * 57.29577951308232;
      min_deg = *std::min_element(ankle.begin(), ankle.end()) * 57.29577951308232;
    }
    int crossing[2] = {0, 0}, impacts = 0;
    for (const auto& st : c.stances) {
      if (st.crossed_lane) ++crossing[st.side];
      if (st.max_bw > 1.5) ++impacts;  // 5 Hz vertical GRF above 1.5 body weights
    }
    std::printf(
        "| %s %s | %s | %d | %.3f | %.2f | %s | %d of %zu | %d | %d / %d | %.2f / %.2f / %.2f | %.1f | %.3f | %.0f "
        "| %.0f | %.0f | %.0f | %.1f / %.1f |\n",
        cell.controller.c_str(), cell.terrain.c_str(),
        s.fell ? (s.fall_reason + " @" + std::to_string(static_cast<int>(s.fall_time_s)) + "s").c_str() : "no",
        s.strides, s.mean_speed_m_per_s, s.mean_stride_time_s, sink, c.unloaded_stances, c.stances.size(),
        impacts, crossing[0], crossing[1], c.mean_first_peak_bw, c.mean_valley_bw, c.mean_second_peak_bw,
        c.mean_net_ankle_work_j, c.mean_net_ankle_work_j / config.subject.mass_kg, c.mean_peak_ankle_power_w,
        s.peak_motor_power_w, c.mean_com_excursion_m * 1e3, c.mean_toe_off_gait_percent,
        toe_off_deg, min_deg);
    std::fflush(stdout);
    maps.push_back(cell.controller + " " + cell.terrain + ": stance ends at " +
                   std::to_string(static_cast<int>(c.mean_stance_percent + 0.5)) + " % of the stride; TC %");
    for (double p : c.tc_percent_at_stride_percent) maps.back() += " " + std::to_string(static_cast<int>(p + 0.5));
    if (curves && !ankle.empty()) {
      // The mean stride every 5 %: knee and hip (deg, left / right), the
      // prosthetic ankle (deg) and its moment (N·m), vertical GRF (BW).
      const auto& k = c.curves;
      int unloaded[2] = {0, 0};
      for (const auto& st : c.stances) unloaded[st.side] += st.unloaded ? 1 : 0;
      std::printf("  unloaded stances left / right: %d / %d\n", unloaded[0], unloaded[1]);
      std::printf("  %%  | knee L/R | hip L/R | ankle L/R | M L/R Nm | GRF L/R | TC%%\n");
      for (int i = 0; i <= 100; i += 5) {
        const double deg = 57.29577951308232;
        std::printf("  %3d | %5.1f %5.1f | %5.1f %5.1f | %5.1f %5.1f | %5.1f %5.1f | %4.2f %4.2f | %3.0f\n", i,
                    k.knee_rad[0][i] * deg, k.knee_rad[1][i] * deg, k.hip_rad[0][i] * deg, k.hip_rad[1][i] * deg,
                    k.ankle_rad[0][i] * deg, k.ankle_rad[1][i] * deg, k.ankle_moment_nm[0][i],
                    k.ankle_moment_nm[1][i], k.grf_n[0][i] / weight_n, k.grf_n[1][i] / weight_n,
                    i < 100 ? c.tc_percent_at_stride_percent[i / 5] : 0.0);
      }
    }
  }
  std::printf("\nThe TC's gait percent at 0, 5, ..., 95 %% of the stride (its phase map):\n");
  for (const std::string& m : maps) std::printf("- %s\n", m.c_str());
  return 0;
}
