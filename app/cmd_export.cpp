// `ankletune export SRC --format json|bin|header --out FILE`: writes a
// parameter set for the device (deploy/parameter_set.h). SRC is a parameter
// set in any format, or a lut.json from `ankletune fit-lut` (its tables go
// into the block; controller parameters from --params or the defaults).
// The device validator runs before anything is written.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "ankletune_version.h"
#include "app/command.h"
#include "datasets/atomic_file.h"
#include "datasets/output_guard.h"
#include "deploy/export_options.h"
#include "deploy/parameter_set.h"
#include "ident/lut_io.h"

namespace ankletune::app {
namespace {

struct ExportArgs {
  std::string source;
  std::string format;
  std::string out;
  std::string params;
  std::string tuning;
  deploy::ExportOverrides overrides;
};

template <typename T>
void AddOptional(CLI::App* cmd, const std::string& name, std::optional<T>* target,
                 const std::string& help) {
  cmd->add_option_function<T>(name, [target](const T& v) { *target = v; }, help);
}

void Run(const ExportArgs& a) {
  datasets::OutputGuard()
      .Input(a.source, "source")
      .Input(a.params, "--params")
      .Input(a.tuning, "--tuning")
      .OutputFile("--out", a.out)
      .Check();
  const std::string text = datasets::ReadFile(a.source);
  deploy::ParameterSet set;
  if (text.find("\"ankletune-lut\"") != std::string::npos) {
    if (!a.params.empty()) {
      set = deploy::ReadParameterSet(a.params);
      set.provenance.sources.push_back(deploy::HashSource("params", a.params));
    }
    const ident::LutTables tables = ident::LoadLutJson(a.source);
    set.block.lut1 = tables.lut1;
    set.block.lut2 = tables.lut2;
    set.block.lut3 = tables.lut3;
    set.provenance.sources.push_back(deploy::HashSource("lut_fit", a.source));
  } else {
    set = deploy::ParseParameterSet(text, a.source);
    set.provenance.sources.push_back(deploy::HashSource("params", a.source));
  }
  if (!a.tuning.empty()) set.provenance.sources.push_back(deploy::HashSource("tuning", a.tuning));
  set.provenance.tool_version = ANKLETUNE_VERSION;
  set.provenance.created_utc = deploy::NowUtcIso();
  deploy::ApplyOverrides(&set, a.overrides);
  const deploy::ParameterFormat format = deploy::ParseParameterFormat(a.format);
  deploy::WriteParameterSet(a.out, set, format);
  std::printf("wrote %s (%s, parameter_set_id %u, generation %u, crc32 0x%08x)\n", a.out.c_str(),
              deploy::ParameterFormatName(format),
              static_cast<unsigned>(set.block.parameter_set_id),
              static_cast<unsigned>(set.block.generation),
              static_cast<unsigned>(deploy::CanonicalBlock(set.block).crc32));
}

void Setup(CLI::App& root) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = root.add_subcommand(
      "export", "Write a parameter set for the device as JSON, binary image, C11 or C++ header");
  cmd->add_option("source", args->source, "parameter set (json/bin/header) or lut.json")
      ->required();
  cmd->add_option("--format", args->format, "json | bin | header (C11) | cpp-header")->required();
  cmd->add_option("--out", args->out, "output file (written atomically)")->required();
  cmd->add_option("--params", args->params,
                  "parameter set whose controller parameters go with a lut.json source");
  cmd->add_option("--tuning", args->tuning, "tuning result the parameters came from (hashed)");
  deploy::ExportOverrides& o = args->overrides;
  AddOptional(cmd, "--subject", &o.subject, "subject id");
  AddOptional(cmd, "--terrain", &o.terrain, "terrain, e.g. 'compliant 25 kN/m'");
  AddOptional(cmd, "--device-serial", &o.device_serial, "device serial number");
  AddOptional(cmd, "--set-id", &o.parameter_set_id, "parameter_set_id");
  AddOptional(cmd, "--generation", &o.generation, "generation number");
  AddOptional(cmd, "--firmware-min", &o.firmware_min, "lowest compatible firmware version");
  AddOptional(cmd, "--firmware-max", &o.firmware_max, "highest compatible firmware version");
  AddOptional(cmd, "--kd", &o.k_d_nm_per_deg, "AC stiffness K_d in N·m/deg");
  AddOptional(cmd, "--feedback-gain", &o.feedback_gain_k_mm_per_deg, "AC feedback gain K in mm/deg");
  AddOptional(cmd, "--bd", &o.b_d_nms_per_deg, "AC damping B_d in N·m·s/deg");
  cmd->callback([args] { Run(*args); });
}

static CommandRegistrar reg("export", &Setup);

}  // namespace
}  // namespace ankletune::app
