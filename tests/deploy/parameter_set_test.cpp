// Parameter set files: JSON / binary / header round trips, file units,
// the binary image checked by Debian's Python (zlib CRC-32, struct), the
// generated header compiled by the C++ compiler, and bad input refused
// with its reason (and before any CAN frame is sent).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "controllers/parameter_block.h"
#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "deploy/can_transport.h"
#include "deploy/parameter_set.h"
#include "deploy/push_file.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;
namespace fs = std::filesystem;
using datasets::InputError;

// The block stores float SI values: file values agree to float precision.
constexpr double kFileTolerance = 1e-5;

class ParameterSetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(ANKLETUNE_BINARY_DIR) / "test_tmp" /
           ("parameter_set_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  ParameterSet Example() const {
    ParameterSet set;
    set.block.admittance.k_d_nm_per_rad = 18.0f * c::kNmPerDegInNmPerRad;
    set.block.admittance.b_d_nms_per_rad = 0.5f;
    set.block.parameter_set_id = 42;
    set.block.generation = 3;
    c::SealParameterBlock(&set.block);
    set.provenance = {"ROA-0007", "S01", "compliant 25 kN/m", "2026-12-13T09:00:00Z", "0.1.0",
                      {{"lut_fit", "fits/lut.json", "fnv1a64:0123456789abcdef"}}};
    set.firmware_min = 0x00010000;
    set.firmware_max = 0x0001FFFF;
    return set;
  }
  std::string Read(const fs::path& p) const { return datasets::ReadFile(p); }
  void Write(const fs::path& p, const std::string& s) const {
    std::ofstream(p, std::ios::binary) << s;
  }
  // The InputError message of f(), or "" if it did not throw.
  template <typename F>
  static std::string ErrorOf(F f) {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(ParameterSetTest, JsonSpeaksFileUnitsAndRoundTripsBitExactly) {
  const ParameterSet set = Example();
  const fs::path p = dir_ / "set.json";
  WriteParameterSet(p, set, ParameterFormat::kJson);
  const nlohmann::json j = nlohmann::json::parse(Read(p));
  // Units of DESIGN.md: N·m/deg, mm, deg (values known from the defaults).
  EXPECT_NEAR(j["admittance"]["k_d_nm_per_deg"].get<double>(), 18.0, kFileTolerance);
  EXPECT_NEAR(j["admittance"]["feedback_gain_k_mm_per_deg"].get<double>(), 0.45, kFileTolerance);
  EXPECT_NEAR(j["tibia"]["leg_length_mm"].get<double>(), 900.0, kFileTolerance);
  EXPECT_NEAR(j["limits"]["ankle_angle_max_deg"].get<double>(), 20.0, kFileTolerance);
  EXPECT_NEAR(j["limits"]["motor_position_max_mm"].get<double>(), 20.0, kFileTolerance);
  EXPECT_EQ(j["lut1"]["x"]["quantity"], "motor_position_mm");
  EXPECT_EQ(j["provenance"]["subject"], "S01");
  EXPECT_EQ(j["schema_version"], c::kParameterSchemaVersion);

  const ParameterSet back = ReadParameterSet(p);
  const c::ParameterBlock canonical = CanonicalBlock(set.block);
  EXPECT_EQ(std::memcmp(&back.block, &canonical, sizeof canonical), 0);
  EXPECT_EQ(back.provenance.sources.size(), 1u);
  EXPECT_EQ(back.provenance.sources[0].hash, "fnv1a64:0123456789abcdef");
  EXPECT_EQ(back.firmware_max, 0x0001FFFFu);
}

TEST_F(ParameterSetTest, BinaryIsTheBlockByteForByteCheckedByPython) {
  const ParameterSet set = Example();
  const fs::path p = dir_ / "set.bin";
  WriteParameterSet(p, set, ParameterFormat::kBinary);
  constexpr size_t kTrailerBytes = 16;  // "ATFC", firmware min, max, CRC-32
  EXPECT_EQ(fs::file_size(p), sizeof(c::ParameterBlock) + kTrailerBytes);
  if (std::system("/usr/bin/python3 -c 'import zlib, struct' 2>/dev/null") != 0) {
    GTEST_SKIP() << "/usr/bin/python3 unavailable";
  }
  // Independent reading: magic, schema, ids, K_d (N·m/rad float at offset
  // 16), the block's CRC-32 of every byte before its last four, then the
  // trailer: 'ATFC', the firmware range and the CRC-32 of all before it.
  const std::string script =
      "import zlib, struct, sys\n"
      "d = open(sys.argv[1], 'rb').read()\n"
      "n = len(d) - 16\n"
      "magic, schema, _, set_id, gen, kd = struct.unpack_from('<IHHIIf', d, 0)\n"
      "crc = struct.unpack_from('<I', d, n - 4)[0]\n"
      "ok = magic == 0x42505441 and schema == 1 and set_id == 42 and gen == 3\n"
      "ok = ok and abs(kd - 18 * 180 / 3.141592653589793) < 1e-3\n"
      "ok = ok and crc == zlib.crc32(d[:n - 4])\n"
      "tag, lo, hi, tcrc = struct.unpack_from('<4sIII', d, n)\n"
      "ok = ok and tag == b'ATFC' and lo == 0x10000 and hi == 0x1FFFF\n"
      "ok = ok and tcrc == zlib.crc32(d[:-4])\n"
      "sys.exit(0 if ok else 1)\n";
  const fs::path py = dir_ / "check.py";
  Write(py, script);
  EXPECT_EQ(std::system(("/usr/bin/python3 " + py.string() + " " + p.string()).c_str()), 0);
  const ParameterSet back = ReadParameterSet(p);
  EXPECT_EQ(back.block.parameter_set_id, 42u);
}

TEST_F(ParameterSetTest, HeaderCompilesAndItsSchemaAssertionBites) {
  const ParameterSet set = Example();
  const fs::path h = dir_ / "set.h";
  WriteParameterSet(h, set, ParameterFormat::kCppHeader);
  const ParameterSet back = ReadParameterSet(h);
  const c::ParameterBlock canonical = CanonicalBlock(set.block);
  EXPECT_EQ(std::memcmp(&back.block, &canonical, sizeof canonical), 0);
  EXPECT_EQ(back.provenance.device_serial, "ROA-0007");
  EXPECT_EQ(back.firmware_min, 0x00010000u);

  // The firmware build: the arrays must describe the image they ship with.
  const std::string prog =
      "#include \"" + h.string() + "\"\n"
      "#include <cstring>\n"
      "static_assert(ankletune_parameter_set::kLut1XCount * ankletune_parameter_set::kLut1YCount"
      " == sizeof(ankletune_parameter_set::kLut1Values) / sizeof(float));\n"
      "int main() {\n"
      "  ankletune::controllers::ParameterBlock b;\n"
      "  std::memcpy(&b, ankletune_parameter_set::kImage, sizeof b);\n"
      "  return b.crc32 == ankletune_parameter_set::kCrc32 &&\n"
      "         b.lut1.values[5] == ankletune_parameter_set::kLut1Values[5] ? 0 : 1;\n"
      "}\n";
  const fs::path cpp = dir_ / "fw.cpp";
  Write(cpp, prog);
  const std::string cxx = "c++ -std=c++17 -I" + std::string(ANKLETUNE_SOURCE_DIR) + " ";
  EXPECT_EQ(std::system((cxx + cpp.string() + " -o " + (dir_ / "fw").string()).c_str()), 0);
  EXPECT_EQ(std::system((dir_ / "fw").string().c_str()), 0);
  // A header made for another schema must not compile.
  std::string text = Read(h);
  text = std::regex_replace(text, std::regex("kParameterSchemaVersion == 1"),
                            "kParameterSchemaVersion == 2");
  Write(dir_ / "other.h", text);
  Write(dir_ / "other.cpp", "#include \"" + (dir_ / "other.h").string() + "\"\nint main() {}\n");
  EXPECT_NE(std::system((cxx + "-fsyntax-only " + (dir_ / "other.cpp").string() + " 2>/dev/null")
                            .c_str()),
            0);
}

TEST_F(ParameterSetTest, DamagedFilesAreRefusedWithTheirReason) {
  const ParameterSet set = Example();
  const fs::path bin = dir_ / "set.bin";
  const fs::path js = dir_ / "set.json";
  WriteParameterSet(bin, set, ParameterFormat::kBinary);
  WriteParameterSet(js, set, ParameterFormat::kJson);
  const std::string bytes = Read(bin);

  Write(dir_ / "short.bin", bytes.substr(0, 5000));
  EXPECT_NE(ErrorOf([&] { ReadParameterSet(dir_ / "short.bin"); }).find("5000 bytes"),
            std::string::npos);
  std::string flipped = bytes;
  flipped[200] = static_cast<char>(flipped[200] ^ 0x04);
  Write(dir_ / "flip.bin", flipped);
  EXPECT_NE(ErrorOf([&] { ReadParameterSet(dir_ / "flip.bin"); }).find("bad_crc"),
            std::string::npos);

  const std::string text = Read(js);
  Write(dir_ / "short.json", text.substr(0, text.size() / 2));
  const std::string truncated = ErrorOf([&] { ReadParameterSet(dir_ / "short.json"); });
  EXPECT_NE(truncated.find("not valid JSON"), std::string::npos) << truncated;
  EXPECT_NE(truncated.find("short.json:"), std::string::npos) << truncated;

  // One digit changed (K_d 18 -> 19): the stored CRC no longer matches.
  const std::string edited =
      std::regex_replace(text, std::regex("\"k_d_nm_per_deg\": 18"), "\"k_d_nm_per_deg\": 19");
  ASSERT_NE(edited, text);
  Write(dir_ / "edited.json", edited);
  EXPECT_NE(ErrorOf([&] { ReadParameterSet(dir_ / "edited.json"); }).find("field 'crc32'"),
            std::string::npos);
  // A deliberate edit without the CRC line: accepted if in range ...
  const std::string no_crc = std::regex_replace(edited, std::regex(",\\s*\"crc32\": \"0x[0-9a-f]+\""), "");
  Write(dir_ / "nocrc.json", no_crc);
  EXPECT_NEAR(ReadParameterSet(dir_ / "nocrc.json").block.admittance.k_d_nm_per_rad,
              19.0f * c::kNmPerDegInNmPerRad, 1e-3f);
  // ... refused with field, value and range when not.
  Write(dir_ / "range.json",
        std::regex_replace(no_crc, std::regex("\"k_d_nm_per_deg\": 19"), "\"k_d_nm_per_deg\": 55"));
  const std::string range = ErrorOf([&] { ReadParameterSet(dir_ / "range.json"); });
  EXPECT_NE(range.find("kd_out_of_range"), std::string::npos) << range;
  EXPECT_NE(range.find("admittance.k_d_nm_per_deg = 55 N·m/deg, expected [4, 40] N·m/deg"),
            std::string::npos)
      << range;
  Write(dir_ / "schema.json",
        std::regex_replace(no_crc, std::regex("\"schema_version\": 1"), "\"schema_version\": 2"));
  EXPECT_NE(ErrorOf([&] { ReadParameterSet(dir_ / "schema.json"); }).find("schema mismatch"),
            std::string::npos);
  Write(dir_ / "typo.json",
        std::regex_replace(no_crc, std::regex("\"b_d_nms_per_deg\""), "\"b_d_nms_per_degree\""));
  EXPECT_NE(ErrorOf([&] { ReadParameterSet(dir_ / "typo.json"); })
                .find("field 'admittance.b_d_nms_per_degree': unknown field"),
            std::string::npos);
  Write(dir_ / "garbage.txt", "hello");
  EXPECT_NE(ErrorOf([&] { ReadParameterSet(dir_ / "garbage.txt"); }).find("not a parameter set"),
            std::string::npos);
}

// Every field the JSON carries and the device checks (the whole block and
// the firmware range of the push envelope) survives every format, both ways,
// and json -> bin -> header -> json is the identity on them.
TEST_F(ParameterSetTest, EveryFormatKeepsWhatTheDeviceChecks) {
  ParameterSet set = Example();
  set.firmware_min = 0x00020000;
  set.firmware_max = 0x0002FFFF;
  const c::ParameterBlock canonical = CanonicalBlock(set.block);
  const ParameterFormat formats[] = {ParameterFormat::kJson, ParameterFormat::kBinary,
                                     ParameterFormat::kHeader};
  auto same = [&](const ParameterSet& back, const std::string& how) {
    EXPECT_EQ(std::memcmp(&back.block, &canonical, sizeof canonical), 0) << how;
    EXPECT_EQ(back.firmware_min, 0x00020000u) << how;
    EXPECT_EQ(back.firmware_max, 0x0002FFFFu) << how;
  };
  for (ParameterFormat from : formats) {
    const fs::path a = dir_ / (std::string("a.") + ParameterFormatName(from));
    WriteParameterSet(a, set, from);
    const ParameterSet first = ReadParameterSet(a);
    same(first, ParameterFormatName(from));
    for (ParameterFormat to : formats) {
      const fs::path b = dir_ / (std::string("b_") + ParameterFormatName(from) + "." +
                                 ParameterFormatName(to));
      WriteParameterSet(b, first, to);
      same(ReadParameterSet(b), std::string(ParameterFormatName(from)) + " -> " +
                                    ParameterFormatName(to));
    }
  }
  ParameterSet chain = set;
  for (ParameterFormat f : {ParameterFormat::kJson, ParameterFormat::kBinary,
                            ParameterFormat::kHeader, ParameterFormat::kJson}) {
    const fs::path p = dir_ / (std::string("chain.") + ParameterFormatName(f));
    WriteParameterSet(p, chain, f);
    chain = ReadParameterSet(p);
  }
  same(chain, "json -> bin -> header -> json");
}

TEST_F(ParameterSetTest, BareBlockWithoutItsFirmwareRangeIsRefused) {
  const ParameterSet set = Example();
  const fs::path bin = dir_ / "set.bin";
  WriteParameterSet(bin, set, ParameterFormat::kBinary);
  const std::string bytes = Read(bin);
  Write(dir_ / "bare.bin", bytes.substr(0, sizeof(c::ParameterBlock)));
  const std::string bare = ErrorOf([&] { ReadParameterSet(dir_ / "bare.bin"); });
  EXPECT_NE(bare.find("firmware range is unknown"), std::string::npos) << bare;
  std::string widened = bytes;
  widened[sizeof(c::ParameterBlock) + 11] = static_cast<char>(0xFF);  // firmware max widened
  Write(dir_ / "widened.bin", widened);
  const std::string e = ErrorOf([&] { ReadParameterSet(dir_ / "widened.bin"); });
  EXPECT_NE(e.find("trailer damaged"), std::string::npos) << e;
}

// A header whose named constants were edited apart from kImage is refused,
// naming the constant, its value and what the image implies.
TEST_F(ParameterSetTest, HeaderConstantsMustAgreeWithTheImage) {
  for (const ParameterFormat format : {ParameterFormat::kHeader, ParameterFormat::kCppHeader}) {
    SCOPED_TRACE(ParameterFormatName(format));
    const ParameterSet set = Example();
    const fs::path h = dir_ / "set.h";
    WriteParameterSet(h, set, format);
    const std::string text = Read(h);
    const c::ParameterBlock canonical = CanonicalBlock(set.block);
    char crc[16];
    std::snprintf(crc, sizeof crc, "0x%08xu", canonical.crc32);
    struct Edit {
      std::string from, to, named;
    };
    const std::vector<Edit> edits = {
        {"kGeneration = 3u;", "kGeneration = 4u;", "kGeneration = 4u, but kImage"},
        {"kParameterSetId = 42u;", "kParameterSetId = 41u;", "kParameterSetId = 41u"},
        {std::string("kCrc32 = ") + crc + ";", "kCrc32 = 0x12345678u;", "kCrc32 = 0x12345678u"},
        {"kFirmwareMax = 0x0001ffffu;", "kFirmwareMax = 0xffffffffu;", "firmware_compat"},
        {"kLut1XCount = ", "kLut1XCount = 1 + ", "kLut1XCount"},
        {"kFirmwareMin = ", "kFirmwareLow = ", "no constant kFirmwareMin"},
    };
    for (const Edit& e : edits) {
      const size_t at = text.find(e.from);
      ASSERT_NE(at, std::string::npos) << e.from << "\n" << text.substr(0, 3000);
      std::string edited = text;
      edited.replace(at, e.from.size(), e.to);
      const fs::path p = dir_ / "edited.h";
      Write(p, edited);
      const std::string error = ErrorOf([&] { ReadParameterSet(p); });
      EXPECT_NE(error.find(e.named), std::string::npos)
          << e.from << " -> " << e.to << ": " << error;
    }
    // The same value in another spelling is the same constant.
    std::string respelled = text;
    respelled.replace(respelled.find("kGeneration = 3u;"), 17, "kGeneration = 0x3;");
    Write(dir_ / "respelled.h", respelled);
    EXPECT_EQ(ReadParameterSet(dir_ / "respelled.h").block.generation, 3u);
  }
}

TEST_F(ParameterSetTest, NothingInvalidIsWritten) {
  ParameterSet set = Example();
  // LUT3 must increase along its moment axis.
  set.block.lut3.values[2] = set.block.lut3.values[1];
  c::SealParameterBlock(&set.block);
  const fs::path p = dir_ / "bad.bin";
  const std::string e = ErrorOf([&] { WriteParameterSet(p, set, ParameterFormat::kBinary); });
  EXPECT_NE(e.find("lut3_not_monotone"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(p));
  // An unsealed edit (CRC stale) is refused too.
  set = Example();
  set.block.admittance.feedback_gain_k = 0.5f;
  EXPECT_NE(ErrorOf([&] { WriteParameterSet(p, set, ParameterFormat::kJson); }).find("bad_crc"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(p));
}

class CountingTransport final : public CanTransport {
 public:
  void Send(const CanFrame&) override { ++sent; }
  std::optional<CanFrame> Receive(int64_t timeout_us) override {
    now_us += timeout_us;
    return std::nullopt;
  }
  int64_t NowUs() override { return now_us; }
  int sent = 0;
  int64_t now_us = 0;
};

TEST_F(ParameterSetTest, BadFileIsRefusedBeforeAnyFrameIsSent) {
  const ParameterSet set = Example();
  const fs::path bin = dir_ / "set.bin";
  WriteParameterSet(bin, set, ParameterFormat::kBinary);
  std::string bytes = Read(bin);
  bytes[1000] = static_cast<char>(bytes[1000] ^ 0x80);
  Write(dir_ / "bad.bin", bytes);
  CountingTransport bus;
  const std::string e = ErrorOf([&] { PushParameterFile(dir_ / "bad.bin", &bus, CanHostOptions{}); });
  EXPECT_NE(e.find("bad_crc"), std::string::npos) << e;
  EXPECT_EQ(bus.sent, 0);
  // A good file does reach the bus (and finds nobody there).
  CanHostOptions o;
  o.command_retries = 1;
  const PushResult r = PushParameterFile(bin, &bus, o);
  EXPECT_GT(bus.sent, 0);
  EXPECT_EQ(r.verdict, PushVerdict::kNotApplied);
  EXPECT_NE(r.message.find("no answer from node 1"), std::string::npos) << r.message;
}

}  // namespace
}  // namespace ankletune::deploy
