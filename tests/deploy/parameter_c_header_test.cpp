// `ankletune export --format header` for C firmware: the header is C11 that
// Debian's gcc accepts with -std=c11 -Wall -Wextra -Werror -pedantic (both
// included from a .c file and compiled as a translation unit of its own),
// carries no C++ (namespaces, constexpr, C++ headers), and a C program built
// from it finds in kImage exactly the bytes of the .bin of the same set.
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "controllers/parameter_block.h"
#include "datasets/atomic_file.h"
#include "deploy/parameter_set.h"

namespace ankletune::deploy {
namespace {
namespace c = ankletune::controllers;
namespace fs = std::filesystem;

class ParameterCHeaderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(ANKLETUNE_BINARY_DIR) / "test_tmp" /
           ("parameter_c_header_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    set_.block.admittance.k_d_nm_per_rad = 20.0f * c::kNmPerDegInNmPerRad;
    set_.block.admittance.b_d_nms_per_rad = 3.0f;
    set_.block.interpolation = static_cast<uint8_t>(c::Interpolation::kCubic);
    set_.block.parameter_set_id = 7;
    set_.block.generation = 2;
    c::SealParameterBlock(&set_.block);
    set_.provenance = {"ROA-0007", "S01", "compliant 25 kN/m", "2026-12-13T09:00:00Z", "0.1.0",
                       {}};
    header_ = dir_ / "tuned.h";
    bin_ = dir_ / "tuned.bin";
    WriteParameterSet(header_, set_, ParameterFormat::kHeader);
    WriteParameterSet(bin_, set_, ParameterFormat::kBinary);
  }
  int Run(const std::string& command) const { return std::system(command.c_str()); }
  void Write(const fs::path& p, const std::string& s) const {
    std::ofstream(p, std::ios::binary) << s;
  }

  fs::path dir_;
  fs::path header_;
  fs::path bin_;
  ParameterSet set_;
};

const char* const kCc = "gcc -std=c11 -Wall -Wextra -Werror -pedantic ";

TEST_F(ParameterCHeaderTest, GccAcceptsItAsC11OnItsOwnAndIncluded) {
  EXPECT_EQ(Run(kCc + std::string("-x c -c ") + header_.string() + " -o " +
                (dir_ / "alone.o").string()),
            0);
  Write(dir_ / "use.c", "#include \"" + header_.string() +
                            "\"\nint image_first_byte(void) { return kImage[0]; }\n");
  EXPECT_EQ(Run(kCc + std::string("-c ") + (dir_ / "use.c").string() + " -o " +
                (dir_ / "use.o").string()),
            0);
}

TEST_F(ParameterCHeaderTest, HasNoCxx) {
  const std::string text = datasets::ReadFile(header_);
  for (const char* token : {"namespace", "constexpr", "static_assert", "#include <c", "inline ",
                            "alignas", "::"}) {
    EXPECT_EQ(text.find(token), std::string::npos) << token;
  }
  EXPECT_NE(text.find("#include <stdint.h>"), std::string::npos);
}

TEST_F(ParameterCHeaderTest, ImageIsTheBinByteForByteAndTheScalarsAgree) {
  // A C program compares kImage with the .bin file and the macros and
  // constants with the image's own fields.
  const std::string prog =
      "#include <stdio.h>\n#include <string.h>\n#include \"" + header_.string() + "\"\n"
      "_Static_assert(sizeof(kImage) == ANKLETUNE_PARAMETER_SET_IMAGE_BYTES, \"size\");\n"
      "static uint32_t u32(const uint8_t* p) {\n"
      "  return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;\n"
      "}\n"
      "int main(int argc, char** argv) {\n"
      "  static uint8_t bin[sizeof(kImage) + 17];\n"
      "  FILE* f = fopen(argv[argc - 1], \"rb\");\n"
      "  if (!f) return 2;\n"
      "  size_t n = fread(bin, 1, sizeof bin, f);\n"
      "  fclose(f);\n"
      // The .bin is the block, then the 16-byte firmware-range trailer.
      "  if (n != sizeof(kImage) + 16 || memcmp(bin, kImage, sizeof(kImage)) != 0) return 3;\n"
      "  if (u32(kImage + 8) != kParameterSetId || u32(kImage + 12) != kGeneration) return 4;\n"
      "  if (u32(kImage + sizeof(kImage) - 4) != kCrc32 ||\n"
      "      kCrc32 != ANKLETUNE_PARAMETER_SET_CRC32) return 5;\n"
      "  if (kLut1XCount * kLut1YCount != (int)(sizeof(kLut1Values) / sizeof(float))) return 6;\n"
      "  return 0;\n"
      "}\n";
  Write(dir_ / "check.c", prog);
  ASSERT_EQ(Run(kCc + (dir_ / "check.c").string() + " -o " + (dir_ / "check").string()), 0);
  EXPECT_EQ(Run((dir_ / "check").string() + " " + bin_.string()), 0);
}

TEST_F(ParameterCHeaderTest, ReadsBackAsTheSameSet) {
  const ParameterSet back = ReadParameterSet(header_);
  const c::ParameterBlock canonical = CanonicalBlock(set_.block);
  EXPECT_EQ(std::memcmp(&back.block, &canonical, sizeof canonical), 0);
  EXPECT_EQ(back.provenance.device_serial, "ROA-0007");
  EXPECT_EQ(ParseParameterFormat("cpp-header"), ParameterFormat::kCppHeader);
  EXPECT_STREQ(ParameterFormatName(ParameterFormat::kHeader), "header");
}

}  // namespace
}  // namespace ankletune::deploy
