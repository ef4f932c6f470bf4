// The parameter block: the one versioned, fixed-layout plain struct the
// device stores and deploy/ sends byte for byte (little-endian, no padding).
// It carries the controller parameters, the operational safety limits and
// the paper's tables (LUT1, LUT2, LUT3 and the gait LUT), sealed with a
// CRC-32 over every byte before the crc32 field.
//
// A block is applied only if ValidateParameterBlock() returns kNone: magic,
// schema version, CRC, every parameter inside the device range (safety.h),
// every LUT axis valid and every value finite, LUT3 strictly increasing along
// its moment axis (more moment always needs more motor travel).
//
// Example:
//   ParameterBlock p = MakeDefaultParameterBlock();
//   p.admittance.k_d_nm_per_rad = 20.0f * kNmPerDegInNmPerRad;
//   p.parameter_set_id = 7;
//   SealParameterBlock(&p);                     // recompute crc32
//   assert(ValidateParameterBlock(p) == ParameterFault::kNone);
#ifndef ANKLETUNE_CONTROLLERS_PARAMETER_BLOCK_H_
#define ANKLETUNE_CONTROLLERS_PARAMETER_BLOCK_H_

#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "controllers/admittance_controller.h"
#include "controllers/lut.h"
#include "controllers/safety.h"
#include "controllers/sea_geometry.h"
#include "controllers/tibia_controller.h"

namespace ankletune::controllers {

// "ATPB" read as a little-endian uint32.
inline constexpr uint32_t kParameterBlockMagic = 0x42505441u;

// Schema changelog (bump on any layout or meaning change, never reuse):
//   1  first layout: header, AdmittanceConfig, TibiaConfig, SafetyLimits,
//      interpolation, LUT1, LUT2, LUT3, gait LUT, crc32.
inline constexpr uint16_t kParameterSchemaVersion = 1;

struct ParameterBlock {
  uint32_t magic;
  uint16_t schema_version;
  uint16_t reserved;
  uint32_t parameter_set_id;  // which tuned set this is (host-assigned)
  uint32_t generation;        // image counter from the host; not interpreted here
  AdmittanceConfig admittance;
  TibiaConfig tibia;
  SafetyLimits limits;
  uint8_t interpolation;  // Interpolation of every table lookup
  uint8_t reserved_bytes[3];
  Lut2d lut1;      // moment_nm = f(motor_position_m, ankle_angle_rad)
  Lut1d lut2;      // unloaded ankle_angle_rad = f(motor_position_m)
  Lut2d lut3;      // motor_position_m = f(ankle_angle_rad, moment_nm)
  Lut2d gait_lut;  // reference ankle_angle_rad = f(gait percent, L_n)
  uint32_t crc32;  // Crc32 of every byte before this field
};

static_assert(std::is_trivially_copyable_v<ParameterBlock>);
static_assert(std::is_standard_layout_v<ParameterBlock>);
static_assert(sizeof(float) == 4);
static_assert(sizeof(LutAxis) == 12);
static_assert(sizeof(Lut1d) == 12 + 4 * kLutMaxNodes);
static_assert(sizeof(Lut2d) == 24 + 4 * kLutMaxNodes * kLutMaxNodes);
static_assert(sizeof(AdmittanceConfig) == 16);
static_assert(sizeof(TibiaConfig) == 48);
static_assert(sizeof(SafetyLimits) == 32);
static_assert(offsetof(ParameterBlock, admittance) == 16);
static_assert(offsetof(ParameterBlock, tibia) == 32);
static_assert(offsetof(ParameterBlock, limits) == 80);
static_assert(offsetof(ParameterBlock, interpolation) == 112);
static_assert(offsetof(ParameterBlock, lut1) == 116);
static_assert(offsetof(ParameterBlock, lut2) == 116 + sizeof(Lut2d));
static_assert(offsetof(ParameterBlock, lut3) == 116 + sizeof(Lut2d) + sizeof(Lut1d));
static_assert(offsetof(ParameterBlock, gait_lut) == 116 + 2 * sizeof(Lut2d) + sizeof(Lut1d));
static_assert(offsetof(ParameterBlock, crc32) == 116 + 3 * sizeof(Lut2d) + sizeof(Lut1d));
static_assert(sizeof(ParameterBlock) == offsetof(ParameterBlock, crc32) + 4,
              "no tail padding");
inline constexpr size_t kParameterBlockSize = sizeof(ParameterBlock);
// A parameter image file (`ankletune export --format bin`) is the block
// followed by a 16-byte firmware-compatibility trailer: "ATFC", the lowest
// and highest firmware version the set is meant for, and the CRC-32 of every
// byte before it (deploy/parameter_set.h). A loader that needs only the
// block reads the first kParameterBlockSize bytes.
inline constexpr size_t kParameterImageTrailerSize = 16;
inline constexpr uint32_t kParameterImageTrailerMagic = 0x43465441u;  // "ATFC"
#if defined(__BYTE_ORDER__) && defined(__ORDER_LITTLE_ENDIAN__)
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the parameter block is defined little-endian");
#endif

// Reasons a block is refused. Numbered once, never renumbered.
enum class ParameterFault : uint8_t {
  kNone = 0,
  kBadMagic = 1,
  kSchemaMismatch = 2,
  kBadCrc = 3,
  kKdOutOfRange = 4,
  kFeedbackGainOutOfRange = 5,
  kDampingOutOfRange = 6,
  kLutAxisInvalid = 7,
  kLut3NotMonotone = 8,
  // From RequestParameterSwap(): the block is valid and accepted but waits
  // for the next safe instant (swing or standstill) to be applied.
  kNotSafeInstant = 9,
  kInertiaOutOfRange = 10,
  kTibiaConfigInvalid = 11,
  kSafetyLimitsInvalid = 12,
  kLutValueNotFinite = 13,
  kInterpolationInvalid = 14,
};

// Short stable name of a fault ("bad_crc", ...), for logs and host messages.
const char* ParameterFaultName(ParameterFault fault);

// CRC-32 of IEEE 802.3 (reflected, polynomial 0xEDB88320, init and final
// xor 0xFFFFFFFF); Crc32("123456789", 9) == 0xCBF43926.
uint32_t Crc32(const void* data, size_t size);
// Continues a CRC: Crc32Update(Crc32Update(0, a), b) == Crc32(a ++ b).
uint32_t Crc32Update(uint32_t crc, const void* data, size_t size);

// Sets magic and schema version and fills crc32 over every byte before it.
void SealParameterBlock(ParameterBlock* block);

// Checks in order: magic, schema, CRC, admittance ranges, tibia config,
// limits, interpolation, LUT axes, LUT values, LUT3 monotonicity; returns
// the first failure.
ParameterFault ValidateParameterBlock(const ParameterBlock& block);

// Adds offset_rad to the gait LUT's reference angle at every node. The TC
// follows q_g + offset; the AC's equilibrium q_e = LUT2(x_d^tc) is the
// unloaded angle of that reference, q_g + offset wherever the stride-length
// blend (eq. (3)) is off. A tuned equilibrium offset travels in the table, so
// the block's layout is unchanged. Host side; reseal the block after.
void ShiftGaitReference(ParameterBlock* block, float offset_rad);

// The ROA defaults: tables from SeaGeometry{}, TibiaConfig{}, SafetyLimits{},
// AC K_d = 15 N m/deg, K = 0.45, B_d = I_d = 0; parameter_set_id 0,
// generation 0; sealed.
ParameterBlock MakeDefaultParameterBlock();
// Same from a given geometry (tables only; the rest as above).
ParameterBlock MakeParameterBlockFromGeometry(const SeaGeometry& geometry);
// The same, written in place (no block-sized temporary on the stack).
void FillParameterBlockFromGeometry(const SeaGeometry& geometry, ParameterBlock* block);

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_PARAMETER_BLOCK_H_
