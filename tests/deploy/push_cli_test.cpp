// Every ending of `ankletune push` (docs/can-protocol.md, "Verdicts and exit
// codes") run through the built binary against the simulated device
// (`--iface sim`, faults from `--faults`): exactly one verdict line, the
// CRC and generation it names, and its exit status.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "controllers/parameter_block.h"
#include "datasets/atomic_file.h"
#include "deploy/parameter_set.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;
namespace fs = std::filesystem;

const fs::path kBinary = fs::path(ANKLETUNE_BINARY_DIR) / "app" / "ankletune";

// The exit statuses the documentation promises, written out here.
constexpr int kApplied = 0;
constexpr int kNothingSent = 2;
constexpr int kNotApplied = 3;
constexpr int kUnknown = 4;

struct CliRun {
  int exit_code = -1;
  std::string out;  // stdout only: where the verdict line goes
  std::vector<std::string> verdicts;
};

CliRun Ankletune(const std::string& args) {
  CliRun r;
  const std::string cmd = "'" + kBinary.string() + "' " + args + " 2>/dev/null";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  std::array<char, 4096> buf{};
  size_t n = 0;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    for (const char* v : {"applied: ", "not applied: ", "unknown: "}) {
      if (line.rfind(v, 0) == 0) r.verdicts.push_back(line);
    }
  }
  return r;
}

std::string Hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

bool Has(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

class PushCliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kBinary)) GTEST_SKIP() << kBinary << " not built";
    dir_ = fs::path(ANKLETUNE_BINARY_DIR) / "test_tmp" /
           ("push_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  // A set the simulated device (firmware 0x00010000) accepts, unless the
  // range says otherwise.
  ParameterSet Set(uint32_t fw_min = 0x00010000, uint32_t fw_max = 0x0001FFFF) const {
    ParameterSet set;
    set.block.admittance.k_d_nm_per_rad = 18.0f * c::kNmPerDegInNmPerRad;
    set.block.parameter_set_id = 42;
    set.block.generation = 3;
    c::SealParameterBlock(&set.block);
    set.firmware_min = fw_min;
    set.firmware_max = fw_max;
    return set;
  }
  fs::path Write(const ParameterSet& set, const std::string& name,
                 ParameterFormat format = ParameterFormat::kJson) const {
    const fs::path p = dir_ / name;
    WriteParameterSet(p, set, format);
    return p;
  }
  static uint32_t Crc(const ParameterSet& set) { return CanonicalBlock(set.block).crc32; }
  fs::path dir_;
};

TEST_F(PushCliTest, CleanPushPrintsTheAppliedLine) {
  const ParameterSet set = Set();
  const CliRun r = Ankletune("push '" + Write(set, "a.json").string() + "' --iface sim --quiet");
  EXPECT_EQ(r.exit_code, kApplied) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_EQ(r.verdicts[0].rfind("applied: node 1 runs CRC " + Hex(Crc(set)) + ", generation 3, slot ", 0),
            0u) << r.verdicts[0];
}

TEST_F(PushCliTest, SetAlreadyActiveIsApplied) {
  ParameterSet set;  // the simulated device starts with the default block
  set.block = c::MakeDefaultParameterBlock();
  const CliRun r = Ankletune("push '" + Write(set, "default.json").string() + "' --iface sim --quiet");
  EXPECT_EQ(r.exit_code, kApplied) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_TRUE(Has(r.verdicts[0], "CRC " + Hex(Crc(set)))) << r.verdicts[0];
  EXPECT_TRUE(Has(r.verdicts[0], "(it was already active)")) << r.verdicts[0];
}

TEST_F(PushCliTest, BadFileIsNotAppliedAndNothingIsSent) {
  const fs::path bad = dir_ / "bad.json";
  datasets::WriteFileAtomic(bad, "{\"format\": \"ankletune-parameter-set\"");
  const CliRun r = Ankletune("push '" + bad.string() + "' --iface sim --quiet");
  EXPECT_EQ(r.exit_code, kNothingSent) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_TRUE(Has(r.verdicts[0], "not valid JSON")) << r.verdicts[0];
  EXPECT_TRUE(Has(r.verdicts[0], "(nothing was sent)")) << r.verdicts[0];
}

TEST_F(PushCliTest, LogPathThatCannotBeCreatedStopsThePushBeforeTheFirstFrame) {
  const fs::path blocker = dir_ / "plain_file";
  datasets::WriteFileAtomic(blocker, "x");
  const fs::path log = blocker / "sub" / "x.log";  // under a file: no directory can be made
  const CliRun r = Ankletune("push '" + Write(Set(), "a.json").string() +
                          "' --iface sim --quiet --log '" + log.string() + "'");
  EXPECT_EQ(r.exit_code, kNothingSent) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_TRUE(Has(r.verdicts[0], "cannot create directory")) << r.verdicts[0];
  EXPECT_TRUE(Has(r.verdicts[0], "(nothing was sent)")) << r.verdicts[0];
}

TEST_F(PushCliTest, BadFaultsTextIsAClearError) {
  const std::string file = Write(Set(), "a.json").string();
  for (const std::string bad : {"drop=2", "drop=abc", "lose=0.1", "drop", "outage=commit"}) {
    const CliRun r = Ankletune("push '" + file + "' --iface sim --quiet --faults '" + bad + "'");
    EXPECT_EQ(r.exit_code, kNothingSent) << bad << "\n" << r.out;
    ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
    EXPECT_TRUE(Has(r.verdicts[0], "--faults '" + bad + "'")) << r.verdicts[0];
    EXPECT_TRUE(Has(r.verdicts[0], "expected comma-separated key=value pairs")) << r.verdicts[0];
  }
  const CliRun r = Ankletune("push '" + file + "' --replay '" + file + "' --quiet --faults drop=0.1");
  EXPECT_EQ(r.exit_code, kNothingSent) << r.out;
  EXPECT_TRUE(Has(r.out, "use --iface sim")) << r.out;
}

TEST_F(PushCliTest, HeaderWhoseConstantsDisagreeWithItsImageIsRefused) {
  const fs::path h = Write(Set(), "set.h", ParameterFormat::kHeader);
  std::string text = datasets::ReadFile(h);
  const std::string from = "kGeneration = 3u;";
  ASSERT_TRUE(Has(text, from));
  text.replace(text.find(from), from.size(), "kGeneration = 4u;");
  datasets::WriteFileAtomic(h, text);
  const CliRun r = Ankletune("push '" + h.string() + "' --iface sim --quiet");
  EXPECT_EQ(r.exit_code, kNothingSent) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_TRUE(Has(r.verdicts[0], "kGeneration = 4u")) << r.verdicts[0];
  const CliRun inspect = Ankletune("inspect '" + h.string() + "'");
  EXPECT_NE(inspect.exit_code, 0) << inspect.out;
}

// The firmware range survives `export --format bin`: the device (firmware
// 0x00010000) refuses a set for 0x20000-0x2FFFF from either form.
TEST_F(PushCliTest, FirmwareRangeRefusalIsNotAppliedFromEveryFormat) {
  const ParameterSet set = Set(0x00020000, 0x0002FFFF);
  const fs::path json = Write(set, "fw.json");
  const fs::path bin = dir_ / "fw.bin";
  const CliRun e = Ankletune("export '" + json.string() + "' --format bin --out '" + bin.string() + "'");
  ASSERT_EQ(e.exit_code, 0) << e.out;
  const fs::path header = dir_ / "fw.h";
  const CliRun eh = Ankletune("export '" + bin.string() + "' --format header --out '" + header.string() + "'");
  ASSERT_EQ(eh.exit_code, 0) << eh.out;
  const uint32_t default_crc = c::MakeDefaultParameterBlock().crc32;
  for (const fs::path& p : {json, bin, header}) {
    const CliRun r = Ankletune("push '" + p.string() + "' --iface sim --quiet");
    EXPECT_EQ(r.exit_code, kNotApplied) << p << "\n" << r.out;
    ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
    EXPECT_TRUE(Has(r.verdicts[0], "0x06040047")) << r.verdicts[0];
    EXPECT_TRUE(Has(r.verdicts[0], "the device keeps CRC " + Hex(default_crc) + ", generation 0"))
        << r.verdicts[0];
  }
}

TEST_F(PushCliTest, SilentBusBeforeCommitIsNotApplied) {
  const CliRun r = Ankletune("push '" + Write(Set(), "a.json").string() +
                          "' --iface sim --quiet --faults outage=0+forever");
  EXPECT_EQ(r.exit_code, kNotApplied) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_TRUE(Has(r.verdicts[0], "no answer from node 1")) << r.verdicts[0];
}

TEST_F(PushCliTest, BusDyingAfterCommitIsUnknownAndSaysHowToFindOut) {
  const ParameterSet set = Set();
  const CliRun r = Ankletune("push '" + Write(set, "a.json").string() +
                          "' --iface sim --quiet --faults outage=commit+forever");
  EXPECT_EQ(r.exit_code, kUnknown) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_EQ(r.verdicts[0].rfind("unknown: ", 0), 0u);
  EXPECT_TRUE(Has(r.verdicts[0], "find out with: ankletune inspect --iface sim --node 1"))
      << r.verdicts[0];
  EXPECT_TRUE(Has(r.verdicts[0], "CRC " + Hex(Crc(set)) + ", generation 3")) << r.verdicts[0];
}

TEST_F(PushCliTest, BriefDropAfterCommitThenConfirmationIsApplied) {
  const ParameterSet set = Set();
  const CliRun r = Ankletune("push '" + Write(set, "a.json").string() +
                          "' --iface sim --quiet --faults outage=commit+400");
  EXPECT_EQ(r.exit_code, kApplied) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_EQ(r.verdicts[0].rfind("applied: node 1 runs CRC " + Hex(Crc(set)) + ", generation 3", 0),
            0u) << r.verdicts[0];
}

// The default silence tolerance rides out a 1 s outage before COMMIT (in
// the middle of the transfer); with no tolerance the same outage ends the
// push, not applied.
TEST_F(PushCliTest, OneSecondOutageBeforeCommitIsRiddenOut) {
  const ParameterSet set = Set();
  const std::string file = Write(set, "a.json").string();
  const CliRun r = Ankletune("push '" + file + "' --iface sim --quiet --faults outage=20+1000");
  EXPECT_EQ(r.exit_code, kApplied) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_TRUE(Has(r.verdicts[0], "CRC " + Hex(Crc(set)))) << r.verdicts[0];
  const CliRun strict = Ankletune("push '" + file + "' --iface sim --quiet --faults outage=0+1000 "
                               "--silence-tolerance-ms 0 --retries 2");
  EXPECT_EQ(strict.exit_code, kNotApplied) << strict.out;
  ASSERT_EQ(strict.verdicts.size(), 1u) << strict.out;
}

TEST_F(PushCliTest, FaultyBusStillEndsInTheAppliedLine) {
  const ParameterSet set = Set();
  const CliRun r = Ankletune("push '" + Write(set, "a.json").string() +
                          "' --iface sim --quiet --faults "
                          "drop=0.1,corrupt=0.01,reorder=0.02,duplicate=0.01,reset=0.00002,seed=11");
  EXPECT_EQ(r.exit_code, kApplied) << r.out;
  ASSERT_EQ(r.verdicts.size(), 1u) << r.out;
  EXPECT_TRUE(Has(r.verdicts[0], "CRC " + Hex(Crc(set)))) << r.verdicts[0];
}

TEST_F(PushCliTest, InspectReadsTheDeviceAndHelpDocumentsTheExitCodes) {
  const CliRun r = Ankletune("inspect --iface sim --node 1");
  EXPECT_EQ(r.exit_code, 0) << r.out;
  EXPECT_TRUE(Has(r.out, "node 1: active CRC " + Hex(c::MakeDefaultParameterBlock().crc32) +
                             ", generation 0")) << r.out;
  const CliRun help = Ankletune("push --help");
  for (const char* line : {"0  applied:", "2  not applied:", "3  not applied:", "4  unknown:",
                           "--silence-tolerance-ms", "--faults"}) {
    EXPECT_TRUE(Has(help.out, line)) << line << "\n" << help.out;
  }
}

}  // namespace
}  // namespace ankletune::deploy
