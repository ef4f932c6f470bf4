// CRC-32, sealing, validation and defaults of the parameter block.
#include "controllers/parameter_block.h"

#include <cmath>
#include <cstring>

namespace ankletune::controllers {
namespace {

// Table of the reflected polynomial, built at compile time.
struct CrcTable {
  uint32_t entry[256];
};

constexpr CrcTable MakeCrcTable() {
  CrcTable t{};
  for (uint32_t i = 0; i < 256; ++i) {
    uint32_t c = i;
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (0xEDB88320u ^ (c >> 1)) : (c >> 1);
    t.entry[i] = c;
  }
  return t;
}

constexpr CrcTable kCrcTable = MakeCrcTable();

bool AllFinite(const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

bool InRange(float v, float lo, float hi) { return v >= lo && v <= hi; }

}  // namespace

uint32_t Crc32Update(uint32_t crc, const void* data, size_t size) {
  const auto* p = static_cast<const uint8_t*>(data);
  uint32_t c = ~crc;
  for (size_t i = 0; i < size; ++i) c = kCrcTable.entry[(c ^ p[i]) & 0xFFu] ^ (c >> 8);
  return ~c;
}

uint32_t Crc32(const void* data, size_t size) { return Crc32Update(0u, data, size); }

const char* ParameterFaultName(ParameterFault fault) {
  switch (fault) {
    case ParameterFault::kNone: return "none";
    case ParameterFault::kBadMagic: return "bad_magic";
    case ParameterFault::kSchemaMismatch: return "schema_mismatch";
    case ParameterFault::kBadCrc: return "bad_crc";
    case ParameterFault::kKdOutOfRange: return "kd_out_of_range";
    case ParameterFault::kFeedbackGainOutOfRange: return "feedback_gain_out_of_range";
    case ParameterFault::kDampingOutOfRange: return "damping_out_of_range";
    case ParameterFault::kLutAxisInvalid: return "lut_axis_invalid";
    case ParameterFault::kLut3NotMonotone: return "lut3_not_monotone";
    case ParameterFault::kNotSafeInstant: return "not_safe_instant";
    case ParameterFault::kInertiaOutOfRange: return "inertia_out_of_range";
    case ParameterFault::kTibiaConfigInvalid: return "tibia_config_invalid";
    case ParameterFault::kSafetyLimitsInvalid: return "safety_limits_invalid";
    case ParameterFault::kLutValueNotFinite: return "lut_value_not_finite";
    case ParameterFault::kInterpolationInvalid: return "interpolation_invalid";
  }
  return "unknown";
}

void SealParameterBlock(ParameterBlock* block) {
  block->magic = kParameterBlockMagic;
  block->schema_version = kParameterSchemaVersion;
  block->crc32 = Crc32(block, offsetof(ParameterBlock, crc32));
}

ParameterFault ValidateParameterBlock(const ParameterBlock& b) {
  if (b.magic != kParameterBlockMagic) return ParameterFault::kBadMagic;
  if (b.schema_version != kParameterSchemaVersion) return ParameterFault::kSchemaMismatch;
  if (Crc32(&b, offsetof(ParameterBlock, crc32)) != b.crc32) return ParameterFault::kBadCrc;
  const AdmittanceConfig& ac = b.admittance;
  if (!InRange(ac.k_d_nm_per_rad, kKdMinNmPerRad, kKdMaxNmPerRad)) {
    return ParameterFault::kKdOutOfRange;
  }
  if (!InRange(ac.feedback_gain_k, kFeedbackGainMin, kFeedbackGainMax)) {
    return ParameterFault::kFeedbackGainOutOfRange;
  }
  if (!InRange(ac.b_d_nms_per_rad, 0.0f, kDampingMaxNmsPerRad)) {
    return ParameterFault::kDampingOutOfRange;
  }
  if (!InRange(ac.i_d_kgm2, 0.0f, kInertiaMaxKgm2)) return ParameterFault::kInertiaOutOfRange;
  if (!IsValidTibiaConfig(b.tibia)) return ParameterFault::kTibiaConfigInvalid;
  if (!AreLimitsValid(b.limits)) return ParameterFault::kSafetyLimitsInvalid;
  if (b.interpolation > static_cast<uint8_t>(Interpolation::kCubic)) {
    return ParameterFault::kInterpolationInvalid;
  }
  const Lut2d* tables2[] = {&b.lut1, &b.lut3, &b.gait_lut};
  for (const Lut2d* t : tables2) {
    if (!IsValidAxis(t->x) || !IsValidAxis(t->y)) return ParameterFault::kLutAxisInvalid;
  }
  if (!IsValidAxis(b.lut2.x)) return ParameterFault::kLutAxisInvalid;
  for (const Lut2d* t : tables2) {
    if (!AllFinite(t->values, t->x.count * t->y.count)) return ParameterFault::kLutValueNotFinite;
  }
  if (!AllFinite(b.lut2.values, b.lut2.x.count)) return ParameterFault::kLutValueNotFinite;
  // LUT3: for every angle, motor position strictly increasing with moment;
  // otherwise the feedforward could command less travel for more moment.
  const Lut2d& l3 = b.lut3;
  for (int ix = 0; ix < l3.x.count; ++ix) {
    for (int iy = 1; iy < l3.y.count; ++iy) {
      if (!(At(l3, ix, iy) > At(l3, ix, iy - 1))) return ParameterFault::kLut3NotMonotone;
    }
  }
  return ParameterFault::kNone;
}

void FillParameterBlockFromGeometry(const SeaGeometry& geometry, ParameterBlock* block) {
  // In place and zeroed byte by byte: a 12 KiB temporary would land on the
  // device stack (ProsthesisController::Init() had a 12.6 KiB frame).
  std::memset(static_cast<void*>(block), 0, sizeof *block);
  ParameterBlock& b = *block;
  b.magic = kParameterBlockMagic;
  b.schema_version = kParameterSchemaVersion;
  b.admittance = AdmittanceConfig{};
  b.tibia = TibiaConfig{};
  b.limits = SafetyLimits{};
  b.interpolation = static_cast<uint8_t>(Interpolation::kLinear);
  FillLutsFromGeometry(geometry, &b.lut1, &b.lut2, &b.lut3);
  FillDefaultGaitLut(&b.gait_lut);
  SealParameterBlock(&b);
}

ParameterBlock MakeParameterBlockFromGeometry(const SeaGeometry& geometry) {
  ParameterBlock b;
  FillParameterBlockFromGeometry(geometry, &b);
  return b;
}

void ShiftGaitReference(ParameterBlock* block, float offset_rad) {
  Lut2d& g = block->gait_lut;
  for (int ix = 0; ix < g.x.count; ++ix) {
    for (int iy = 0; iy < g.y.count; ++iy) At(g, ix, iy) += offset_rad;
  }
}

ParameterBlock MakeDefaultParameterBlock() { return MakeParameterBlockFromGeometry(SeaGeometry{}); }

}  // namespace ankletune::controllers
