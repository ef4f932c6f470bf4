// `ankletune import FILE.c3d|FILE.csv --map MAP.toml --out SESSION_DIR
//  [--ankle-side left|right] [--mass-kg M] [--leg-length-m L] [--speed V]
//  [--report REPORT.json]`: turn a lab recording
// into a session directory (datasets/import.h), printing what was mapped,
// detected and left out.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "ankletune_version.h"
#include "app/command.h"
#include "datasets/atomic_file.h"
#include "datasets/column_map.h"
#include "datasets/content_hash.h"
#include "datasets/import.h"
#include "datasets/input_error.h"
#include "datasets/output_guard.h"
#include "datasets/session_io.h"

namespace ankletune::app {
namespace {

struct ImportArgs {
  std::string input;
  std::string map;
  std::string out;
  std::string ankle_side;
  std::string report;
  std::optional<double> mass_kg, leg_length_m, speed_m_per_s;
  bool quiet = false;
  bool force = false;
};

nlohmann::json ReportJson(const datasets::ImportReport& r, const ImportArgs& a) {
  nlohmann::json j;
  j["tool"] = std::string("ankletune ") + ANKLETUNE_VERSION;
  j["input"] = a.input;
  j["input_fnv1a64"] = datasets::HashFileFnv1a64(a.input);
  j["map"] = a.map;
  j["map_fnv1a64"] = datasets::HashFileFnv1a64(a.map);
  j["session"] = a.out;
  j["axes"] = r.axes;
  j["axes_detected"] = r.axes_detected;
  j["axes_reason"] = r.axes_reason;
  j["markers"] = r.markers;
  j["missing_roles"] = r.missing_roles;
  j["contacts"] = nlohmann::json::array();
  for (const auto& c : r.contacts) {
    j["contacts"].push_back({{"plate", c.plate + 1}, {"start_s", c.start_s}, {"end_s", c.end_s},
                             {"frames", c.frames}, {"foot", c.foot},
                             {"peak_force_n", c.peak_force_n}, {"frames_left", c.frames_left},
                             {"frames_right", c.frames_right},
                             {"frames_dropped", c.frames_dropped}});
  }
  j["contacts_left_out"] = r.contacts_left_out;
  j["events"] = r.events;
  j["speed_m_per_s"] = r.speed_m_per_s;
  j["speed_source"] = r.speed_source;
  j["assumed"] = r.assumed;
  j["notes"] = r.notes;
  return j;
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<ImportArgs>();
  CLI::App* cmd = root.add_subcommand(
      "import", "Import a lab recording (C3D, a CSV table or a Vicon Nexus CSV export) into a session directory");
  cmd->add_option("input", args->input, "recording: .c3d, or .csv (a CSV table, or a Vicon Nexus export: first line Trajectories / Model Outputs / Devices)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--map", args->map, "import map (TOML; examples in datasets/example/maps/)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--out", args->out, "session directory to write (replaced atomically; refused if it holds files no ankletune command wrote, unless --force)")->required();
  cmd->add_option("--ankle-side", args->ankle_side,
                  "CSV: which side's ankle channels fill prosthesis.csv (default: the map's "
                  "subject.prosthetic_side)")
      ->check(CLI::IsMember({"left", "right"}));
  cmd->add_option("--report", args->report, "also write the import report as JSON here");
  cmd->add_option("--mass-kg", args->mass_kg,
                  "subject body mass (overrides the map and the recording)")
      ->check(CLI::Range(10.0, 300.0));
  cmd->add_option("--leg-length-m", args->leg_length_m,
                  "subject leg length (overrides the map and the recording)")
      ->check(CLI::Range(0.3, 1.5));
  cmd->add_option("--speed", args->speed_m_per_s,
                  "walking / belt speed in m/s (overrides the map, belt columns and markers)")
      ->check(CLI::Range(0.01, 5.0));
  cmd->add_flag("-q,--quiet", args->quiet, "print nothing on success");
  cmd->add_flag("--force", args->force, "replace an existing output directory even if it holds files no ankletune command wrote");
  cmd->callback([args] {
    datasets::OutputGuard(args->force)
        .Input(args->input, "recording")
        .Input(args->map, "--map")
        .OutputDirectory("--out", args->out)
        .OutputFile("--report", args->report)
        .Check();
    const datasets::ImportMap map = datasets::ReadImportMap(args->map);
    datasets::ImportOptions options;
    if (args->ankle_side == "left") options.ankle_side = datasets::Side::kLeft;
    if (args->ankle_side == "right") options.ankle_side = datasets::Side::kRight;
    options.mass_kg = args->mass_kg;
    options.leg_length_m = args->leg_length_m;
    options.speed_m_per_s = args->speed_m_per_s;
    datasets::ImportReport report;
    const datasets::Session session = datasets::ImportRecording(args->input, map, &report, options);
    // The session must read back as it will be read for analysis (the same
    // finite, plausible numbers): it is checked in the staging tree and only
    // then put in place, so a refused import leaves --out as it was.
    {
      datasets::AtomicDirectory out(args->out);
      datasets::WriteSession(out.staging(), session);
      try {
        datasets::ReadSession(out.staging());
      } catch (const datasets::InputError& e) {
        std::string why = e.what();
        const std::string staging = out.staging().string();
        for (size_t at = why.find(staging); at != std::string::npos; at = why.find(staging)) {
          why.replace(at, staging.size(), args->out);
        }
        throw datasets::InputError(args->input + ": the imported session would not read back, "
                                   "nothing written: " + why);
      }
      out.Commit();
    }
    if (!args->report.empty()) {
      datasets::WriteFileAtomic(args->report, ReportJson(report, *args).dump(2) + "\n");
    }
    if (!args->quiet) {
      std::printf("imported %s -> %s (%zu marker frames at %.0f Hz, %zu events)\n",
                  args->input.c_str(), args->out.c_str(), session.markers.size(),
                  session.meta.marker_rate_hz, session.recorded_events.size());
      std::fputs(report.Summary().c_str(), stdout);
    }
  });
}

CommandRegistrar reg("import", &Setup);

}  // namespace
}  // namespace ankletune::app
