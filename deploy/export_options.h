// What `ankletune export` may change on the way out: provenance and the
// controller parameters given on the command line in file units (N·m/deg,
// mm/deg, N·m·s/deg), converted with datasets/units.h; the block is then
// resealed so the CRC covers the new values (the validator still runs when
// the file is written).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include "deploy/parameter_set.h"

namespace ankletune::deploy {

struct ExportOverrides {
  std::optional<std::string> subject;
  std::optional<std::string> terrain;
  std::optional<std::string> device_serial;
  std::optional<uint32_t> parameter_set_id;
  std::optional<uint32_t> generation;
  std::optional<uint32_t> firmware_min;
  std::optional<uint32_t> firmware_max;
  std::optional<double> k_d_nm_per_deg;
  std::optional<double> feedback_gain_k_mm_per_deg;
  std::optional<double> b_d_nms_per_deg;
};

void ApplyOverrides(ParameterSet* set, const ExportOverrides& overrides);

// {role, path, "fnv1a64:<hex>"} of a file (throws InputError if unreadable).
SourceRecord HashSource(const std::string& role, const std::filesystem::path& path);

// Current UTC time as "YYYY-MM-DDThh:mm:ssZ".
std::string NowUtcIso();

}  // namespace ankletune::deploy
