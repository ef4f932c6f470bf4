// Parameter set files: JSON, binary image, C++ header (see parameter_set.h).
#include "deploy/parameter_set.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "datasets/json_text.h"
#include "datasets/units.h"
#include "deploy/header_constants.h"
#include "deploy/parameter_fields.h"

namespace ankletune::deploy {
namespace c = ankletune::controllers;
using datasets::InputError;
using json = nlohmann::ordered_json;

namespace {

std::string Hex32(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

std::string Num(float si, UnitConversion to, UnitConversion from) {
  return FormatNumber(ReadableValue(si, to, from));
}

const ScalarField& FieldByKey(const char* key) {
  for (const ScalarField& f : ScalarFields()) {
    if (std::strcmp(f.key, key) == 0) return f;
  }
  throw std::logic_error(std::string("no parameter field ") + key);
}

std::string RangeDetail(const c::ParameterBlock& b, const char* key, float lo, float hi) {
  const ScalarField& f = FieldByKey(key);
  return std::string(f.group) + "." + f.key + " = " + Num(GetScalar(b, f), f.to_file, f.from_file) +
         " " + f.unit + ", expected [" + Num(lo, f.to_file, f.from_file) + ", " +
         Num(hi, f.to_file, f.from_file) + "] " + f.unit;
}

std::string FaultDetail(const c::ParameterBlock& b, c::ParameterFault fault) {
  using F = c::ParameterFault;
  switch (fault) {
    case F::kBadMagic:
      return "magic " + Hex32(b.magic) + ", expected " + Hex32(c::kParameterBlockMagic) +
             " ('ATPB')";
    case F::kSchemaMismatch:
      return "schema_version " + std::to_string(b.schema_version) + ", this ankletune and its "
             "firmware speak schema " + std::to_string(c::kParameterSchemaVersion);
    case F::kBadCrc:
      return "crc32 " + Hex32(b.crc32) + " stored, " +
             Hex32(c::Crc32(&b, offsetof(c::ParameterBlock, crc32))) +
             " computed: the block is damaged";
    case F::kKdOutOfRange:
      return RangeDetail(b, "k_d_nm_per_deg", c::kKdMinNmPerRad, c::kKdMaxNmPerRad);
    case F::kFeedbackGainOutOfRange:
      return RangeDetail(b, "feedback_gain_k_mm_per_deg", c::kFeedbackGainMin,
                         c::kFeedbackGainMax);
    case F::kDampingOutOfRange:
      return RangeDetail(b, "b_d_nms_per_deg", 0.0f, c::kDampingMaxNmsPerRad);
    case F::kInertiaOutOfRange:
      return RangeDetail(b, "i_d_kgm2", 0.0f, c::kInertiaMaxKgm2);
    case F::kLut3NotMonotone: {
      const c::Lut2d& t = b.lut3;
      for (int ix = 0; ix < t.x.count; ++ix) {
        for (int iy = 1; iy < t.y.count; ++iy) {
          if (!(c::At(t, ix, iy) > c::At(t, ix, iy - 1))) {
            return "lut3.motor_position_mm must increase with moment; at ankle_angle_deg = " +
                   FormatNumber(datasets::units::RadToDeg(static_cast<double>(c::AxisNode(t.x, ix)))) +
                   " it goes " +
                   FormatNumber(datasets::units::MToMm(static_cast<double>(c::At(t, ix, iy - 1)))) +
                   " -> " + FormatNumber(datasets::units::MToMm(static_cast<double>(c::At(t, ix, iy)))) +
                   " mm between moment_nm = " + FormatNumber(static_cast<double>(c::AxisNode(t.y, iy - 1))) + " and " +
                   FormatNumber(static_cast<double>(c::AxisNode(t.y, iy)));
          }
        }
      }
      return "lut3 not monotone";
    }
    case F::kLutAxisInvalid:
      return "a table axis has count outside [2, " + std::to_string(c::kLutMaxNodes) +
             "] or a non-positive step";
    case F::kLutValueNotFinite:
      return "a table value is NaN or infinite";
    case F::kTibiaConfigInvalid:
      return "a tibia.* parameter is outside its range (tibia_controller.h)";
    case F::kSafetyLimitsInvalid:
      return "limits.* are not ordered or leave the hard envelope (safety.h: motor "
             "[-30, 30] mm, speed <= 500 mm/s, angle [-45, 45] deg)";
    case F::kInterpolationInvalid:
      return "interpolation " + std::to_string(b.interpolation) + ", expected 0 (linear) or 1 (cubic)";
    default:
      return c::ParameterFaultName(fault);
  }
}

class Reader {
 public:
  explicit Reader(std::string where) : where_(std::move(where)) {}
  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw InputError(where_ + ": field '" + field + "': " + what);
  }
  const json& Get(const json& obj, const std::string& key, const std::string& path) const {
    if (!obj.is_object()) Fail(path, "expected an object, got " + obj.dump());
    auto it = obj.find(key);
    if (it == obj.end()) Fail(path + key, "missing");
    return *it;
  }
  double Number(const json& obj, const std::string& key, const std::string& path,
                const char* unit) const {
    const json& v = Get(obj, key, path);
    if (!v.is_number()) Fail(path + key, v.dump() + " is not a number (" + unit + ")");
    return v.get<double>();
  }
  float Float(double v, const std::string& field) const {
    if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max())) {
      Fail(field, FormatNumber(v) + " is outside the float range");
    }
    return static_cast<float>(v);
  }
  uint32_t Unsigned(const json& obj, const std::string& key, const std::string& path,
                    uint64_t max) const {
    const json& v = Get(obj, key, path);
    if (!v.is_number_integer() || (v.is_number_integer() && v.get<int64_t>() < 0) ||
        v.get<uint64_t>() > max) {
      Fail(path + key, v.dump() + " is not an integer in [0, " + std::to_string(max) + "]");
    }
    return static_cast<uint32_t>(v.get<uint64_t>());
  }
  std::string String(const json& obj, const std::string& key, const std::string& path) const {
    const json& v = Get(obj, key, path);
    if (!v.is_string()) Fail(path + key, v.dump() + " is not a string");
    return v.get<std::string>();
  }
  void OnlyKeys(const json& obj, const std::set<std::string>& allowed,
                const std::string& path) const {
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      if (allowed.count(it.key()) == 0) Fail(path + it.key(), "unknown field");
    }
  }
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

json AxisJson(const c::LutAxis& a, const AxisSpec& s) {
  json j;
  j["quantity"] = s.quantity;
  j["min"] = ReadableValue(a.min, s.to_file, s.from_file);
  j["step"] = ReadableValue(a.step, s.to_file, s.from_file);
  j["count"] = a.count;
  return j;
}

c::LutAxis ReadAxis(const Reader& rd, const json& table, const char* key, const AxisSpec& s,
                    const std::string& path) {
  const json& a = rd.Get(table, key, path);
  const std::string p = path + key + ".";
  rd.OnlyKeys(a, {"quantity", "min", "step", "count"}, p);
  if (rd.String(a, "quantity", p) != s.quantity) {
    rd.Fail(p + "quantity", "'" + rd.String(a, "quantity", p) + "', expected '" + s.quantity + "'");
  }
  c::LutAxis axis{};
  axis.min = rd.Float(s.from_file(rd.Number(a, "min", p, s.unit)), p + "min");
  axis.step = rd.Float(s.from_file(rd.Number(a, "step", p, s.unit)), p + "step");
  axis.count = static_cast<uint16_t>(rd.Unsigned(a, "count", p, c::kLutMaxNodes));
  if (axis.count < 2) rd.Fail(p + "count", std::to_string(axis.count) + ", expected 2.." +
                                                std::to_string(c::kLutMaxNodes));
  return axis;
}

json ProvenanceJson(const ParameterSet& set) {
  const Provenance& p = set.provenance;
  json j;
  j["device_serial"] = p.device_serial;
  j["subject"] = p.subject;
  j["terrain"] = p.terrain;
  j["created_utc"] = p.created_utc;
  j["tool_version"] = p.tool_version;
  json sources = json::array();
  for (const SourceRecord& s : p.sources) {
    sources.push_back({{"role", s.role}, {"path", s.path}, {"hash", s.hash}});
  }
  j["sources"] = sources;
  return j;
}

void ReadProvenance(const Reader& rd, const json& j, ParameterSet* set) {
  const std::string p = "provenance.";
  rd.OnlyKeys(j, {"device_serial", "subject", "terrain", "created_utc", "tool_version", "sources"},
              p);
  Provenance& pv = set->provenance;
  pv.device_serial = rd.String(j, "device_serial", p);
  pv.subject = rd.String(j, "subject", p);
  pv.terrain = rd.String(j, "terrain", p);
  pv.created_utc = rd.String(j, "created_utc", p);
  pv.tool_version = rd.String(j, "tool_version", p);
  const json& sources = rd.Get(j, "sources", p);
  if (!sources.is_array()) rd.Fail(p + "sources", "expected an array");
  for (size_t i = 0; i < sources.size(); ++i) {
    const std::string sp = p + "sources[" + std::to_string(i) + "].";
    rd.OnlyKeys(sources[i], {"role", "path", "hash"}, sp);
    pv.sources.push_back(
        {rd.String(sources[i], "role", sp), rd.String(sources[i], "path", sp),
         rd.String(sources[i], "hash", sp)});
  }
}

void ReadFirmwareCompat(const Reader& rd, const json& j, ParameterSet* set) {
  const json& fc = rd.Get(j, "firmware_compat", "");
  rd.OnlyKeys(fc, {"min", "max"}, "firmware_compat.");
  set->firmware_min = rd.Unsigned(fc, "min", "firmware_compat.", 0xFFFFFFFFu);
  set->firmware_max = rd.Unsigned(fc, "max", "firmware_compat.", 0xFFFFFFFFu);
  if (set->firmware_min > set->firmware_max) {
    rd.Fail("firmware_compat", "min " + std::to_string(set->firmware_min) + " > max " +
                                   std::to_string(set->firmware_max));
  }
}

}  // namespace

ParameterFormat ParseParameterFormat(const std::string& name) {
  if (name == "json") return ParameterFormat::kJson;
  if (name == "bin") return ParameterFormat::kBinary;
  if (name == "header") return ParameterFormat::kHeader;
  if (name == "cpp-header") return ParameterFormat::kCppHeader;
  throw InputError("--format '" + name + "': expected json, bin, header or cpp-header");
}

const char* ParameterFormatName(ParameterFormat format) {
  switch (format) {
    case ParameterFormat::kJson: return "json";
    case ParameterFormat::kBinary: return "bin";
    case ParameterFormat::kHeader: return "header";
    case ParameterFormat::kCppHeader: return "cpp-header";
  }
  return "?";
}

c::ParameterBlock CanonicalBlock(const c::ParameterBlock& block) {
  c::ParameterBlock b = block;
  b.reserved = 0;
  std::memset(b.reserved_bytes, 0, sizeof b.reserved_bytes);
  b.limits.reserved = 0.0f;
  for (const TableSpec& spec : TableSpecs()) {
    TableRef t = GetTable(&b, spec);
    t.x->reserved = 0;
    if (t.y != nullptr) t.y->reserved = 0;
    const int n = TableValueCount(b, spec);
    for (int i = n; i < t.capacity; ++i) t.values[i] = 0.0f;
  }
  c::SealParameterBlock(&b);
  return b;
}

void ValidateParameterSet(const ParameterSet& set, const std::string& where) {
  const c::ParameterFault fault = c::ValidateParameterBlock(set.block);
  if (fault != c::ParameterFault::kNone) {
    throw InputError(where + ": refused by the device validator (" +
                     c::ParameterFaultName(fault) + "): " + FaultDetail(set.block, fault));
  }
  if (set.firmware_min > set.firmware_max) {
    throw InputError(where + ": firmware_compat min " + std::to_string(set.firmware_min) +
                     " > max " + std::to_string(set.firmware_max));
  }
}

std::vector<uint8_t> BlockBytes(const c::ParameterBlock& block) {
  std::vector<uint8_t> v(sizeof block);
  std::memcpy(v.data(), &block, sizeof block);
  return v;
}

std::string FormatParameterJson(const ParameterSet& set) {
  const c::ParameterBlock b = CanonicalBlock(set.block);
  json j;
  j["format"] = kParameterSetFormat;
  j["format_version"] = kParameterSetFormatVersion;
  j["schema_version"] = b.schema_version;
  j["parameter_set_id"] = b.parameter_set_id;
  j["generation"] = b.generation;
  j["firmware_compat"] = {{"min", set.firmware_min}, {"max", set.firmware_max}};
  j["provenance"] = ProvenanceJson(set);
  j["interpolation"] = b.interpolation == static_cast<uint8_t>(c::Interpolation::kCubic)
                           ? "cubic"
                           : "linear";
  for (const ScalarField& f : ScalarFields()) {
    j[f.group][f.key] = ReadableValue(GetScalar(b, f), f.to_file, f.from_file);
  }
  c::ParameterBlock copy = b;
  for (const TableSpec& spec : TableSpecs()) {
    TableRef t = GetTable(&copy, spec);
    json table;
    table["x"] = AxisJson(*t.x, spec.x);
    if (spec.two_d) table["y"] = AxisJson(*t.y, spec.y);
    json values = json::array();
    const int n = TableValueCount(b, spec);
    for (int i = 0; i < n; ++i) {
      values.push_back(ReadableValue(t.values[i], spec.values_to_file, spec.values_from_file));
    }
    table[spec.values_key] = values;
    j[spec.name] = table;
  }
  j["crc32"] = Hex32(b.crc32);
  return j.dump(2) + "\n";
}

ParameterSet ParseParameterJson(const std::string& text, const std::string& where) {
  const json j = datasets::ParseJsonText(text, where);
  Reader rd(where);
  if (!j.is_object()) rd.Fail("", "expected a JSON object");
  std::set<std::string> allowed = {"format",        "format_version", "schema_version",
                                   "parameter_set_id", "generation", "firmware_compat",
                                   "provenance",    "interpolation",  "admittance",
                                   "tibia",         "limits",         "crc32"};
  for (const TableSpec& s : TableSpecs()) allowed.insert(s.name);
  rd.OnlyKeys(j, allowed, "");
  if (rd.String(j, "format", "") != kParameterSetFormat) {
    rd.Fail("format", "'" + rd.String(j, "format", "") + "', expected '" + kParameterSetFormat + "'");
  }
  if (rd.Unsigned(j, "format_version", "", 1000) != kParameterSetFormatVersion) {
    rd.Fail("format_version", "expected " + std::to_string(kParameterSetFormatVersion));
  }
  const uint32_t schema = rd.Unsigned(j, "schema_version", "", 0xFFFF);
  if (schema != c::kParameterSchemaVersion) {
    rd.Fail("schema_version", "schema mismatch: file has " + std::to_string(schema) +
                                  ", this ankletune and its firmware speak " +
                                  std::to_string(c::kParameterSchemaVersion));
  }
  ParameterSet set;
  c::ParameterBlock& b = set.block;
  b = c::ParameterBlock{};  // value-initialised: every byte the JSON does not set is 0
  b.parameter_set_id = rd.Unsigned(j, "parameter_set_id", "", 0xFFFFFFFFu);
  b.generation = rd.Unsigned(j, "generation", "", 0xFFFFFFFFu);
  ReadFirmwareCompat(rd, j, &set);
  ReadProvenance(rd, rd.Get(j, "provenance", ""), &set);
  const std::string interp = rd.String(j, "interpolation", "");
  if (interp == "linear") {
    b.interpolation = static_cast<uint8_t>(c::Interpolation::kLinear);
  } else if (interp == "cubic") {
    b.interpolation = static_cast<uint8_t>(c::Interpolation::kCubic);
  } else {
    rd.Fail("interpolation", "'" + interp + "', expected 'linear' or 'cubic'");
  }
  for (const char* group : {"admittance", "tibia", "limits"}) {
    const json& g = rd.Get(j, group, "");
    std::set<std::string> keys;
    for (const ScalarField& f : ScalarFields()) {
      if (std::strcmp(f.group, group) == 0) keys.insert(f.key);
    }
    rd.OnlyKeys(g, keys, std::string(group) + ".");
  }
  for (const ScalarField& f : ScalarFields()) {
    const std::string path = std::string(f.group) + ".";
    const double v = rd.Number(rd.Get(j, f.group, ""), f.key, path, f.unit);
    // Judged in the key's own unit: the N·m/rad a N·m/deg key becomes is not what the user wrote.
    const double si_max = static_cast<double>(std::numeric_limits<float>::max());
    if (!(std::fabs(f.from_file(v)) <= si_max)) {
      rd.Fail(path + f.key, FormatNumber(v) + " " + f.unit + " is outside the float range (±" +
                                FormatNumber(std::fabs(f.to_file(si_max))) + " " + f.unit + ")");
    }
    SetScalar(&b, f, rd.Float(f.from_file(v), path + f.key));
  }
  for (const TableSpec& spec : TableSpecs()) {
    const json& table = rd.Get(j, spec.name, "");
    const std::string path = std::string(spec.name) + ".";
    std::set<std::string> keys = {"x", spec.values_key};
    if (spec.two_d) keys.insert("y");
    rd.OnlyKeys(table, keys, path);
    TableRef t = GetTable(&b, spec);
    *t.x = ReadAxis(rd, table, "x", spec.x, path);
    if (spec.two_d) *t.y = ReadAxis(rd, table, "y", spec.y, path);
    const int n = TableValueCount(b, spec);
    const json& values = rd.Get(table, spec.values_key, path);
    const std::string vp = path + spec.values_key;
    if (!values.is_array() || static_cast<int>(values.size()) != n) {
      rd.Fail(vp, "expected an array of " + std::to_string(n) + " numbers (" + spec.values_unit +
                      "), got " + (values.is_array() ? std::to_string(values.size()) + " entries"
                                                     : values.dump()));
    }
    for (int i = 0; i < n; ++i) {
      const std::string ip = vp + "[" + std::to_string(i) + "]";
      if (!values[static_cast<size_t>(i)].is_number()) {
        rd.Fail(ip, values[static_cast<size_t>(i)].dump() + " is not a number");
      }
      t.values[i] = rd.Float(spec.values_from_file(values[static_cast<size_t>(i)].get<double>()), ip);
    }
  }
  b.magic = c::kParameterBlockMagic;
  b.schema_version = c::kParameterSchemaVersion;
  c::SealParameterBlock(&b);
  if (j.contains("crc32")) {
    const std::string stored = rd.String(j, "crc32", "");
    if (stored != Hex32(b.crc32)) {
      rd.Fail("crc32", stored + " in the file, " + Hex32(b.crc32) +
                           " computed from its values: the file is damaged (after a deliberate "
                           "edit, delete the crc32 line)");
    }
  }
  ValidateParameterSet(set, where);
  return set;
}

namespace {

// The trailer after the block in a binary image (controllers/parameter_block.h).
void PutU32(std::string* out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out->push_back(static_cast<char>((v >> (8 * i)) & 0xFFu));
}
uint32_t GetU32(const std::string& bytes, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) {
    v |= static_cast<uint32_t>(static_cast<uint8_t>(bytes[at + static_cast<size_t>(i)])) << (8 * i);
  }
  return v;
}

// Exactly one ParameterBlock's bytes, validated.
ParameterSet ParseBlockBytes(const std::string& bytes, const std::string& where) {
  ParameterSet set;
  std::memcpy(&set.block, bytes.data(), sizeof set.block);
  ValidateParameterSet(set, where);
  return set;
}

}  // namespace

std::string FormatParameterBinary(const ParameterSet& set) {
  const c::ParameterBlock b = CanonicalBlock(set.block);
  std::string out(reinterpret_cast<const char*>(&b), sizeof b);
  PutU32(&out, c::kParameterImageTrailerMagic);
  PutU32(&out, set.firmware_min);
  PutU32(&out, set.firmware_max);
  PutU32(&out, c::Crc32(out.data(), out.size()));
  return out;
}

ParameterSet ParseParameterBinary(const std::string& bytes, const std::string& where) {
  constexpr size_t kBlock = sizeof(c::ParameterBlock);
  constexpr size_t kImage = kBlock + c::kParameterImageTrailerSize;
  if (bytes.size() == kBlock) {
    throw InputError(where + ": a bare parameter block of " + std::to_string(kBlock) +
                     " bytes without its firmware-compatibility trailer (written by an "
                     "ankletune before the trailer existed): its firmware range is unknown; "
                     "export it again from its JSON");
  }
  if (bytes.size() != kImage) {
    throw InputError(where + ": " + std::to_string(bytes.size()) + " bytes, a schema-" +
                     std::to_string(c::kParameterSchemaVersion) + " parameter image is " +
                     std::to_string(kImage) + " bytes (block " + std::to_string(kBlock) +
                     " + trailer " + std::to_string(c::kParameterImageTrailerSize) + "; " +
                     (bytes.size() < kImage ? "truncated" : "trailing data") + ")");
  }
  ParameterSet set = ParseBlockBytes(bytes.substr(0, kBlock), where);
  const uint32_t magic = GetU32(bytes, kBlock);
  const uint32_t stored = GetU32(bytes, kImage - 4);
  const uint32_t computed = c::Crc32(bytes.data(), kImage - 4);
  if (magic != c::kParameterImageTrailerMagic || stored != computed) {
    throw InputError(where + ": firmware-compatibility trailer damaged (magic " +
                     Hex32(magic) + ", expected " + Hex32(c::kParameterImageTrailerMagic) +
                     " 'ATFC'; crc32 " + Hex32(stored) + " stored, " + Hex32(computed) +
                     " computed)");
  }
  set.firmware_min = GetU32(bytes, kBlock + 4);
  set.firmware_max = GetU32(bytes, kBlock + 8);
  ValidateParameterSet(set, where);
  return set;
}

// The comment lines both header forms open with after their first line:
// subject, set id, the scalar parameters in file units, and the provenance
// line ParseParameterHeader() reads back.
namespace {
std::string HeaderComment(const ParameterSet& set, const c::ParameterBlock& b) {
  json prov = ProvenanceJson(set);
  prov["firmware_compat"] = {{"min", set.firmware_min}, {"max", set.firmware_max}};
  std::string h;
  h += "// subject '" + set.provenance.subject + "', terrain '" + set.provenance.terrain +
       "', device '" + set.provenance.device_serial + "', created " +
       set.provenance.created_utc + "\n";
  h += "// parameter_set_id " + std::to_string(b.parameter_set_id) + ", generation " +
       std::to_string(b.generation) + ", CRC-32 " + Hex32(b.crc32) + "\n";
  for (const ScalarField& f : ScalarFields()) {
    h += "//   " + std::string(f.group) + "." + f.key + " = " +
         FormatNumber(ReadableValue(GetScalar(b, f), f.to_file, f.from_file)) + " " + f.unit +
         "\n";
  }
  h += "// ankletune-provenance: " + prov.dump() + "\n";
  return h;
}
}  // namespace

// C11 form: what a C firmware build includes. Plain C (no namespaces, no
// C++ headers, no constexpr): file-scope static const objects marked unused
// (a firmware that includes the header for kImage alone compiles warning-
// free with -Wall -Wextra -Werror), macros for what C needs as constant
// expressions, and the same provenance line and kImage array as the C++ form
// so that ParseParameterHeader() reads either.
std::string FormatParameterHeader(const ParameterSet& set) {
  const c::ParameterBlock b = CanonicalBlock(set.block);
  const std::string unused = " ANKLETUNE_PARAMETER_SET_UNUSED";  // before each name
  std::string h;
  h += "/* Parameter set for the ankletune prosthesis controller, generated by ankletune " +
       set.provenance.tool_version + ": do not edit. C11 (also valid C++). */\n";
  h += HeaderComment(set, b);
  h += "#ifndef ANKLETUNE_PARAMETER_SET_H_\n#define ANKLETUNE_PARAMETER_SET_H_\n\n";
  h += "#include <stdint.h>\n\n";
  h += "#if defined(__GNUC__)\n#define ANKLETUNE_PARAMETER_SET_UNUSED __attribute__((unused))\n"
       "#else\n#define ANKLETUNE_PARAMETER_SET_UNUSED\n#endif\n";
  h += "#if defined(__GNUC__)\n#define ANKLETUNE_PARAMETER_SET_ALIGNED(n) __attribute__((aligned(n)))\n"
       "#else\n#define ANKLETUNE_PARAMETER_SET_ALIGNED(n) _Alignas(n)\n#endif\n\n";
  h += "// The firmware checks these against its own build (schema and block size).\n";
  h += "#define ANKLETUNE_PARAMETER_SET_SCHEMA_VERSION " + std::to_string(b.schema_version) + "\n";
  h += "#define ANKLETUNE_PARAMETER_SET_IMAGE_BYTES " + std::to_string(sizeof b) + "\n";
  h += "#define ANKLETUNE_PARAMETER_SET_GENERATION " + std::to_string(b.generation) + "u\n";
  h += "#define ANKLETUNE_PARAMETER_SET_CRC32 " + Hex32(b.crc32) + "u\n\n";
  // The constants every header form writes (deploy/header_constants.h), so
  // that a C11 header read back is checked against its kImage as the C++ one.
  for (const HeaderConstant& k : HeaderConstants(set)) {
    if (!k.comment.empty() || k.array) h += "\n";
    h += FormatCConstant(k, unused);
  }
  h += "\n#endif  // ANKLETUNE_PARAMETER_SET_H_\n";
  return h;
}

std::string FormatParameterCppHeader(const ParameterSet& set) {
  const c::ParameterBlock b = CanonicalBlock(set.block);
  std::string h;
  h += "// Parameter set for the ankletune prosthesis controller, generated by ankletune " +
       set.provenance.tool_version + ": do not edit.\n";
  h += HeaderComment(set, b);
  h += "#pragma once\n\n#include <cstdint>\n\n#include \"controllers/parameter_block.h\"\n\n";
  h += "static_assert(ankletune::controllers::kParameterSchemaVersion == " +
       std::to_string(b.schema_version) +
       ",\n              \"this parameter set was generated for parameter schema " +
       std::to_string(b.schema_version) + "\");\n";
  h += "static_assert(sizeof(ankletune::controllers::ParameterBlock) == " +
       std::to_string(sizeof b) + ",\n              \"parameter block layout differs\");\n\n";
  h += "namespace ankletune_parameter_set {\n\n";
  for (const HeaderConstant& k : HeaderConstants(set)) {
    if (!k.comment.empty() || k.array) h += "\n";
    h += FormatCppConstant(k);
  }
  h += "\n}  // namespace ankletune_parameter_set\n";
  return h;
}

ParameterSet ParseParameterHeader(const std::string& text, const std::string& where) {
  const std::optional<FoundConstant> image = FindHeaderConstant(text, "kImage", where);
  if (!image) {
    throw InputError(where + ": no 'kImage' array: not a header written by ankletune export");
  }
  std::string bytes;
  for (const std::string& token : image->tokens) {
    char* stop = nullptr;
    const unsigned long v = std::strtoul(token.c_str(), &stop, 0);
    if (stop == token.c_str() || *stop != '\0' || v > 255) {
      throw InputError(where + ":" + TextPosition(text, image->offset + 1) + ": kImage entry '" +
                       token + "' is not a byte");
    }
    bytes.push_back(static_cast<char>(v));
  }
  if (bytes.size() != sizeof(c::ParameterBlock)) {
    throw InputError(where + ": kImage holds " + std::to_string(bytes.size()) + " bytes, a "
                     "schema-" + std::to_string(c::kParameterSchemaVersion) + " block is " +
                     std::to_string(sizeof(c::ParameterBlock)));
  }
  ParameterSet set = ParseBlockBytes(bytes, where + " (kImage)");
  // The firmware range: its constants, which the provenance line repeats.
  uint32_t* range[2] = {&set.firmware_min, &set.firmware_max};
  const char* names[2] = {"kFirmwareMin", "kFirmwareMax"};
  for (int i = 0; i < 2; ++i) {
    const std::optional<FoundConstant> f = FindHeaderConstant(text, names[i], where);
    unsigned long long v = 0;
    bool ok = f && f->tokens.size() == 1;
    if (ok) {
      char* stop = nullptr;
      std::string t = f->tokens[0];
      while (!t.empty() && (t.back() == 'u' || t.back() == 'U')) t.pop_back();
      v = std::strtoull(t.c_str(), &stop, 0);
      ok = stop != t.c_str() && *stop == '\0' && v <= 0xFFFFFFFFull && t[0] != '-';
    }
    if (!ok) {
      throw InputError(where + ": " + (f ? "constant " + std::string(names[i]) + " is not a "
                                              "32-bit unsigned integer"
                                         : "no constant " + std::string(names[i]) +
                                               " (a header from an ankletune that did not "
                                               "write the firmware range): export it again"));
    }
    *range[i] = static_cast<uint32_t>(v);
  }
  const std::string tag = "// ankletune-provenance: ";
  const size_t pv = text.find(tag);
  if (pv != std::string::npos) {
    const size_t eol = text.find('\n', pv);
    const std::string line = text.substr(pv + tag.size(), eol == std::string::npos ? std::string::npos : eol - pv - tag.size());
    json j;
    try {
      j = json::parse(line);
    } catch (const json::parse_error& e) {
      throw InputError(where + ": provenance line is not valid JSON (" + e.what() + ")");
    }
    Reader rd(where + " (provenance line)");
    ParameterSet stated;
    ReadFirmwareCompat(rd, j, &stated);
    if (stated.firmware_min != set.firmware_min || stated.firmware_max != set.firmware_max) {
      rd.Fail("firmware_compat", "[" + Hex32(stated.firmware_min) + ", " +
                                     Hex32(stated.firmware_max) + "] but kFirmwareMin/Max say [" +
                                     Hex32(set.firmware_min) + ", " + Hex32(set.firmware_max) +
                                     "]: export the header again");
    }
    json rest = j;
    rest.erase("firmware_compat");
    ReadProvenance(rd, rest, &set);
  }
  ValidateParameterSet(set, where);
  CheckHeaderConstants(text, set, where);
  return set;
}

ParameterFormat DetectParameterFormat(const std::string& content, const std::string& where) {
  if (content.size() >= 4 && std::memcmp(content.data(), "ATPB", 4) == 0) {
    return ParameterFormat::kBinary;
  }
  const size_t first = content.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && content[first] == '{') return ParameterFormat::kJson;
  if (content.find("ankletune_parameter_set") != std::string::npos ||
      content.find("kImage[") != std::string::npos) {
    return ParameterFormat::kHeader;
  }
  throw InputError(where + ": not a parameter set (expected JSON, a binary image starting "
                           "'ATPB', or a header from ankletune export)");
}

ParameterSet ParseParameterSet(const std::string& content, const std::string& where) {
  switch (DetectParameterFormat(content, where)) {
    case ParameterFormat::kJson: return ParseParameterJson(content, where);
    case ParameterFormat::kBinary: return ParseParameterBinary(content, where);
    case ParameterFormat::kHeader: return ParseParameterHeader(content, where);
    case ParameterFormat::kCppHeader: return ParseParameterHeader(content, where);
  }
  throw InputError(where + ": unknown format");
}

ParameterSet ReadParameterSet(const std::filesystem::path& path) {
  return ParseParameterSet(datasets::ReadFile(path), path.string());
}

void WriteParameterSet(const std::filesystem::path& path, const ParameterSet& set,
                       ParameterFormat format) {
  ValidateParameterSet(set, path.string());
  std::string content;
  switch (format) {
    case ParameterFormat::kJson: content = FormatParameterJson(set); break;
    case ParameterFormat::kBinary: content = FormatParameterBinary(set); break;
    case ParameterFormat::kHeader: content = FormatParameterHeader(set); break;
    case ParameterFormat::kCppHeader: content = FormatParameterCppHeader(set); break;
  }
  datasets::WriteFileAtomic(path, content);
}

}  // namespace ankletune::deploy
