// `ankletune simulate CONFIG.toml --out SESSION_DIR`: run a simulated trial
// (sim/simulate.h) and write it as a session (datasets/session_io.h), plus a
// machine-readable summary SESSION_DIR.summary.json. The config is checked
// whole before anything runs. A fall still writes the recorded part and
// exits 2, naming the time and cause.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>

#include "ankletune_version.h"
#include "app/command.h"
#include "datasets/atomic_file.h"
#include "datasets/content_hash.h"
#include "datasets/output_guard.h"
#include "datasets/session_io.h"
#include "sim/simulate.h"

namespace ankletune::app {
namespace {

struct SimulateArgs {
  std::string config;
  std::string out;
  bool quiet = false;
  bool force = false;
};

std::string SummaryJson(const sim::SimulationSummary& s, const std::string& config_path,
                        const std::string& config_text) {
  std::ostringstream os;
  os.precision(10);
  os << "{\n  \"tool\": \"ankletune " << ANKLETUNE_VERSION << "\",\n"
     << "  \"config\": \"" << config_path << "\",\n"
     << "  \"config_hash\": \"" << datasets::Fnv1a64Hex(config_text) << "\",\n"
     << "  \"fell\": " << (s.fell ? "true" : "false") << ",\n"
     << "  \"fell_in_warmup\": " << (s.fell_in_warmup ? "true" : "false") << ",\n"
     << "  \"fall_time_s\": " << s.fall_time_s << ",\n"
     << "  \"fall_reason\": \"" << s.fall_reason << "\",\n"
     << "  \"strides\": " << s.strides << ",\n"
     << "  \"duration_s\": " << s.duration_s << ",\n"
     << "  \"mean_speed_m_per_s\": " << s.mean_speed_m_per_s << ",\n"
     << "  \"mean_stride_time_s\": " << s.mean_stride_time_s << ",\n"
     << "  \"peak_deflection_left_mm\": " << s.peak_deflection_left_m * 1e3 << ",\n"
     << "  \"peak_deflection_right_mm\": " << s.peak_deflection_right_m * 1e3 << ",\n"
     << "  \"max_deflection_left_mm\": " << s.max_deflection_left_m * 1e3 << ",\n"
     << "  \"max_deflection_right_mm\": " << s.max_deflection_right_m * 1e3 << ",\n"
     << "  \"peak_motor_power_w\": " << s.peak_motor_power_w << ",\n"
     << "  \"device_faults\": " << s.device_faults << ",\n"
     << "  \"stances\": " << s.checks.stances.size() << ",\n"
     << "  \"unloaded_stances\": " << s.checks.unloaded_stances << ",\n"
     << "  \"crossing_stances\": " << s.checks.crossing_stances << ",\n"
     << "  \"crossing_stance_strikes_s\": [";
  const char* sep = "";
  for (const sim::StanceRecord& r : s.checks.stances) {
    if (!r.crossed_lane) continue;
    os << sep << "{\"side\": \"" << (r.side == 0 ? "left" : "right") << "\", \"strike_s\": " << r.strike_s << "}";
    sep = ", ";
  }
  os << "],\n"
     << "  \"mean_net_prosthetic_ankle_work_j\": " << s.checks.mean_net_ankle_work_j << ",\n"
     << "  \"mean_peak_prosthetic_ankle_power_w\": " << s.checks.mean_peak_ankle_power_w << ",\n"
     << "  \"mean_com_vertical_excursion_mm\": " << s.checks.mean_com_excursion_m * 1e3 << ",\n"
     << "  \"mean_vgrf_first_peak_bw\": " << s.checks.mean_first_peak_bw << ",\n"
     << "  \"mean_vgrf_valley_bw\": " << s.checks.mean_valley_bw << ",\n"
     << "  \"mean_vgrf_second_peak_bw\": " << s.checks.mean_second_peak_bw << ",\n"
     << "  \"stance_max_vgrf_bw\": [";
  sep = "";
  for (const sim::StanceRecord& r : s.checks.stances) {
    os << sep << r.max_bw;
    sep = ", ";
  }
  os << "]\n}\n";
  return os.str();
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = root.add_subcommand(
      "simulate", "Simulate a walking trial (MuJoCo walker, real prosthesis controller) and "
                  "write it as a session");
  cmd->add_option("config", args->config, "simulation config (.toml)")->required();
  cmd->add_option("--out", args->out, "session directory to write")->required();
  cmd->add_flag("--quiet", args->quiet, "no progress line");
  cmd->add_flag("--force", args->force, "replace an existing output directory even if it holds files no ankletune command wrote");
  cmd->callback([args] {
    // Everything is validated here, before the simulation starts.
    datasets::OutputGuard(args->force)
        .Input(args->config, "config")
        .OutputDirectory("--out", args->out)
        .OutputFile("summary", args->out + ".summary.json")
        .Check();
    const sim::SimulationConfig config = sim::LoadSimulationConfig(args->config);
    const std::string config_text = datasets::ReadFile(args->config);
    sim::ProgressCallback progress;
    if (!args->quiet) {
      progress = [](int done, int total) {
        std::fprintf(stderr, "\rsimulate: stride %d/%d", done, total);
        std::fflush(stderr);
      };
    }
    const sim::SimulationResult result = sim::Simulate(config, progress);
    if (!args->quiet) std::fputc('\n', stderr);
    const sim::SimulationSummary& s = result.summary;
    if (s.fell_in_warmup) {
      std::printf("fell during the warm-up at %.2f s (%s): nothing recorded, nothing written\n",
                  s.fall_time_s, s.fall_reason.c_str());
      ExitCode() = 2;
      return;
    }
    datasets::WriteSession(args->out, result.session);
    datasets::WriteFileAtomic(args->out + ".summary.json",
                              SummaryJson(s, args->config, config_text));
    // Per-stride peak (mean over strides of each stride's deepest sink) and
    // the one-sample maximum, left / right belt (sim/README.md).
    std::printf("%s: %d strides, %.1f s, speed %.3f m/s, stride %.3f s, belt deflection "
                "%.1f / %.1f mm per stride (max %.1f / %.1f mm), peak motor power %.0f W\n",
                args->out.c_str(), s.strides, s.duration_s, s.mean_speed_m_per_s,
                s.mean_stride_time_s, s.peak_deflection_left_m * 1e3,
                s.peak_deflection_right_m * 1e3, s.max_deflection_left_m * 1e3,
                s.max_deflection_right_m * 1e3, s.peak_motor_power_w);
    if (s.checks.crossing_stances > 0 || s.checks.unloaded_stances > 0)
      std::printf("%d of %zu stances loaded the other belt, %d left the belt between strike and "
                  "toe-off (listed in %s.summary.json)\n",
                  s.checks.crossing_stances, s.checks.stances.size(), s.checks.unloaded_stances,
                  args->out.c_str());
    if (s.fell) {
      std::printf("fell at %.2f s: %s\n", s.fall_time_s, s.fall_reason.c_str());
      ExitCode() = 2;
    }
  });
}

static CommandRegistrar reg("simulate", &Setup);

}  // namespace
}  // namespace ankletune::app
