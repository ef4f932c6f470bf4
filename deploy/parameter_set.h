// A parameter set: the device's controllers::ParameterBlock (controller
// parameters, safety limits, LUT1/LUT2/LUT3, gait LUT) plus where it came
// from, and its three file forms (issue 10):
//   json    for people and tools: every field in file units (deg, mm, N·m,
//           N·m/deg; DESIGN.md), tables as {x, y axes, values}, provenance,
//           and the block's CRC-32 (remove "crc32" after a hand edit; it is
//           then recomputed, otherwise a mismatch means a damaged file);
//   bin     the ParameterBlock byte for byte, little-endian, sealed with its
//           CRC-32: what a firmware loads without parsing (no provenance),
//           then a 16-byte trailer with the firmware range and its own CRC-32
//           (controllers/parameter_block.h, kParameterImageTrailerSize);
//   header  a C11 header for firmware builds (also valid C++): constant
//           arrays of the tables, the scalar parameters, the firmware range,
//           the image bytes (the .bin's), and macros with the schema version
//           and image size the firmware checks against its own build;
//   cpp-header  the same as C++ (namespace ankletune_parameter_set,
//           constexpr, a static_assert on the firmware's schema version).
// Constants that disagree with the image are refused on reading
// (deploy/header_constants.h). Every field the device checks (the whole
// block, the firmware range) is carried by all forms: json -> bin -> header
// -> json is the identity on them; the provenance lives in json and headers.
// Every reader and writer runs the device's own ValidateParameterBlock()
// (controllers/parameter_block.h): nothing invalid is read without an error
// naming file, field, value and range, and nothing invalid is written.
//
// Example:
//   ParameterSet set = ReadParameterSet("tuned.json");        // any format
//   WriteParameterSet("tuned.bin", set, ParameterFormat::kBinary);
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "controllers/parameter_block.h"

namespace ankletune::deploy {

inline constexpr const char* kParameterSetFormat = "ankletune-parameter-set";
inline constexpr int kParameterSetFormatVersion = 1;

struct SourceRecord {
  std::string role;  // "lut_fit", "tuning", "params", ...
  std::string path;
  std::string hash;  // "fnv1a64:<16 hex>"
};

struct Provenance {
  std::string device_serial;
  std::string subject;
  std::string terrain;
  std::string created_utc;   // ISO 8601
  std::string tool_version;  // ankletune version that wrote it
  std::vector<SourceRecord> sources;
};

struct ParameterSet {
  controllers::ParameterBlock block = controllers::MakeDefaultParameterBlock();
  Provenance provenance;
  // Firmware versions the set is meant for (CAN envelope range).
  uint32_t firmware_min = 0;
  uint32_t firmware_max = 0xFFFFFFFF;
};

enum class ParameterFormat { kJson, kBinary, kHeader, kCppHeader };

// "json" | "bin" | "header" | "cpp-header"; throws InputError otherwise.
ParameterFormat ParseParameterFormat(const std::string& name);
const char* ParameterFormatName(ParameterFormat format);

// Zeroes the bytes that carry no meaning (reserved fields, table entries
// beyond the axis counts) and reseals, so all three forms of one set have
// the same bytes and CRC.
controllers::ParameterBlock CanonicalBlock(const controllers::ParameterBlock& block);

// Throws datasets::InputError("<where>: ...") when the device validator
// refuses the block: names the fault, the field, its value and range.
void ValidateParameterSet(const ParameterSet& set, const std::string& where);

// Detects the format from the content (image magic, JSON object, header).
ParameterFormat DetectParameterFormat(const std::string& content, const std::string& where);
ParameterSet ReadParameterSet(const std::filesystem::path& path);
ParameterSet ParseParameterSet(const std::string& content, const std::string& where);
// Validates, then writes atomically (datasets::WriteFileAtomic).
void WriteParameterSet(const std::filesystem::path& path, const ParameterSet& set,
                       ParameterFormat format);

std::string FormatParameterJson(const ParameterSet& set);
std::string FormatParameterBinary(const ParameterSet& set);
std::string FormatParameterHeader(const ParameterSet& set);     // C11
std::string FormatParameterCppHeader(const ParameterSet& set);  // C++17
ParameterSet ParseParameterJson(const std::string& text, const std::string& where);
ParameterSet ParseParameterBinary(const std::string& bytes, const std::string& where);
ParameterSet ParseParameterHeader(const std::string& text, const std::string& where);

// The block as the bytes the device stores (for the CAN push).
std::vector<uint8_t> BlockBytes(const controllers::ParameterBlock& block);

}  // namespace ankletune::deploy
