// Parameter block: CRC-32 against the standard check value and against
// Python's zlib, golden layout, validation codes.
#include "controllers/parameter_block.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>

namespace ankletune::controllers {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr float kFloatTolerance = 1e-4f;

TEST(Crc32, StandardCheckValue) {
  EXPECT_EQ(Crc32("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(Crc32("", 0), 0u);
  // Chaining equals one pass.
  EXPECT_EQ(Crc32Update(Crc32Update(0u, "12345", 5), "6789", 4), 0xCBF43926u);
}

std::string Hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%08x", v);
  return buf;
}

TEST(Crc32, MatchesPythonZlibOnTheDefaultBlock) {
  const ParameterBlock p = MakeDefaultParameterBlock();
  const std::string path = std::string(ANKLETUNE_BINARY_DIR) + "/controllers_crc_fixture.bin";
  {
    std::ofstream f(path, std::ios::binary);
    f.write(reinterpret_cast<const char*>(&p), offsetof(ParameterBlock, crc32));
  }
  const std::string cmd = "/usr/bin/python3 -c \"import zlib,sys; print('%08x' % zlib.crc32(open('" +
                          path + "','rb').read()))\"";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char out[64] = {0};
  ASSERT_NE(std::fgets(out, sizeof(out), pipe), nullptr);
  pclose(pipe);
  std::remove(path.c_str());
  EXPECT_EQ(std::string(out, 8), Hex(p.crc32));
}

TEST(ParameterBlock, GoldenLayout) {
  EXPECT_EQ(sizeof(ParameterBlock), 116u + 3u * 4120u + 140u + 4u);
  const ParameterBlock p = MakeDefaultParameterBlock();
  unsigned char bytes[8];
  std::memcpy(bytes, &p, 8);
  EXPECT_EQ(std::string(reinterpret_cast<char*>(bytes), 4), "ATPB");
  EXPECT_EQ(bytes[4], kParameterSchemaVersion & 0xFF);
  EXPECT_EQ(bytes[5], kParameterSchemaVersion >> 8);
}

TEST(ParameterBlock, DefaultsAreThePapers) {
  const ParameterBlock p = MakeDefaultParameterBlock();
  EXPECT_EQ(ValidateParameterBlock(p), ParameterFault::kNone);
  EXPECT_NEAR(static_cast<double>(p.admittance.k_d_nm_per_rad) * kPi / 180.0, 15.0, kFloatTolerance);
  EXPECT_EQ(p.admittance.feedback_gain_k, 0.45f);
  EXPECT_EQ(p.admittance.b_d_nms_per_rad, 0.0f);
  EXPECT_EQ(p.admittance.i_d_kgm2, 0.0f);
  EXPECT_EQ(p.lut1.x.count, kLutMaxNodes);
  // The tables come from the default geometry.
  const SeaGeometry g;
  EXPECT_NEAR(Evaluate(p.lut1, 0.004f, 0.05f).value, SeaAnkleMoment(g, 0.004f, 0.05f), 0.05f);
}

// Mutates a default block, reseals it, and returns the validation result.
template <typename F>
ParameterFault Mutated(F f, bool reseal = true) {
  ParameterBlock p = MakeDefaultParameterBlock();
  f(p);
  if (reseal) SealParameterBlock(&p);
  return ValidateParameterBlock(p);
}

TEST(ParameterBlock, EachFaultHasItsCode) {
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.magic ^= 1u; }, false), ParameterFault::kBadMagic);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.schema_version = 99; }, false),
            ParameterFault::kSchemaMismatch);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.lut3.values[100] += 1e-3f; }, false),
            ParameterFault::kBadCrc);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.crc32 ^= 0x80u; }, false), ParameterFault::kBadCrc);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.admittance.k_d_nm_per_rad = 100.0f; }),
            ParameterFault::kKdOutOfRange);
  EXPECT_EQ(Mutated([](ParameterBlock& p) {
              p.admittance.k_d_nm_per_rad = std::numeric_limits<float>::quiet_NaN();
            }),
            ParameterFault::kKdOutOfRange);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.admittance.feedback_gain_k = -0.1f; }),
            ParameterFault::kFeedbackGainOutOfRange);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.admittance.b_d_nms_per_rad = -1.0f; }),
            ParameterFault::kDampingOutOfRange);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.admittance.i_d_kgm2 = 50.0f; }),
            ParameterFault::kInertiaOutOfRange);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.tibia.ssp_stride_length_m = 0.0f; }),
            ParameterFault::kTibiaConfigInvalid);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.limits.motor_position_max_m = 1.0f; }),
            ParameterFault::kSafetyLimitsInvalid);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.interpolation = 7; }),
            ParameterFault::kInterpolationInvalid);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.lut1.x.count = 1; }),
            ParameterFault::kLutAxisInvalid);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.gait_lut.y.step = 0.0f; }),
            ParameterFault::kLutAxisInvalid);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { p.lut2.values[3] = std::numeric_limits<float>::infinity(); }),
            ParameterFault::kLutValueNotFinite);
  EXPECT_EQ(Mutated([](ParameterBlock& p) { At(p.lut3, 5, 10) = At(p.lut3, 5, 9); }),
            ParameterFault::kLut3NotMonotone);
  EXPECT_STREQ(ParameterFaultName(ParameterFault::kBadCrc), "bad_crc");
  EXPECT_STREQ(ParameterFaultName(ParameterFault::kKdOutOfRange), "kd_out_of_range");
}

TEST(ParameterBlock, FaultNumbersAreStable) {
  // Never renumbered: logs and the CAN status frame carry these values.
  EXPECT_EQ(static_cast<int>(ParameterFault::kNone), 0);
  EXPECT_EQ(static_cast<int>(ParameterFault::kBadMagic), 1);
  EXPECT_EQ(static_cast<int>(ParameterFault::kSchemaMismatch), 2);
  EXPECT_EQ(static_cast<int>(ParameterFault::kBadCrc), 3);
  EXPECT_EQ(static_cast<int>(ParameterFault::kKdOutOfRange), 4);
  EXPECT_EQ(static_cast<int>(ParameterFault::kFeedbackGainOutOfRange), 5);
  EXPECT_EQ(static_cast<int>(ParameterFault::kDampingOutOfRange), 6);
  EXPECT_EQ(static_cast<int>(ParameterFault::kLutAxisInvalid), 7);
  EXPECT_EQ(static_cast<int>(ParameterFault::kLut3NotMonotone), 8);
  EXPECT_EQ(static_cast<int>(ParameterFault::kNotSafeInstant), 9);
}

// The tuned equilibrium offset travels in the gait LUT: every reference the
// TC reads, between nodes too and with either interpolation, moves by it.
TEST(ParameterBlock, ShiftGaitReferenceMovesEveryReferenceByTheOffset) {
  constexpr float kOffsetRad = 0.0436f;  // 2.5 deg
  const ParameterBlock before = MakeDefaultParameterBlock();
  ParameterBlock after = before;
  ShiftGaitReference(&after, kOffsetRad);
  SealParameterBlock(&after);
  EXPECT_EQ(ValidateParameterBlock(after), ParameterFault::kNone);
  for (Interpolation mode : {Interpolation::kLinear, Interpolation::kCubic}) {
    for (float percent = 0.0f; percent <= 100.0f; percent += 3.7f) {
      for (float ln = 0.0f; ln <= 1.5f; ln += 0.13f) {
        const float a = Evaluate(before.gait_lut, percent, ln, mode).value;
        const float b = Evaluate(after.gait_lut, percent, ln, mode).value;
        EXPECT_NEAR(b - a, kOffsetRad, 1e-6f) << percent << " % , L_n " << ln;
      }
    }
  }
}

}  // namespace
}  // namespace ankletune::controllers
