// candump log files: the can-utils format line by line, interoperability
// with python-can (Debian's python3-can reads what ankletune writes and
// writes what ankletune reads), and record/replay of a whole push.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include "controllers/can_parameter_hooks.h"
#include "controllers/can_receiver.h"
#include "controllers/parameter_block.h"
#include "datasets/atomic_file.h"
#include "datasets/input_error.h"
#include "deploy/can_host.h"
#include "deploy/candump_log.h"
#include "deploy/loopback_bus.h"
#include "deploy/parameter_set.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;
namespace fs = std::filesystem;

constexpr int64_t kStartEpochUs = 1436509052249713;

bool HavePythonCan() {
  return std::system("/usr/bin/python3 -c 'import can.io' >/dev/null 2>&1") == 0;
}

fs::path TempDir(const std::string& name) {
  fs::path d = fs::path(ANKLETUNE_BINARY_DIR) / "test_tmp" / ("candump_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(CandumpLine, ParsesAndFormatsEveryKind) {
  CandumpRecord r = ParseCandumpLine("(1436509052.249713) can0 123#DEADBEEF", "t");
  EXPECT_EQ(r.time_us, 1436509052249713);
  EXPECT_EQ(r.iface, "can0");
  EXPECT_EQ(r.frame.id, 0x123u);
  EXPECT_EQ(r.frame.len, 4);
  EXPECT_EQ(r.frame.flags, 0);
  EXPECT_EQ(r.frame.data[0], 0xDE);
  EXPECT_EQ(r.frame.data[3], 0xEF);
  EXPECT_EQ(FormatCandumpLine(r), "(1436509052.249713) can0 123#DEADBEEF");

  r = ParseCandumpLine("(1436509052.249713) can1 123##1DEADBEEF", "t");
  EXPECT_EQ(r.frame.flags, c::kCanFlagFd | c::kCanFlagBrs);
  EXPECT_EQ(FormatCandumpFrame(r.frame), "123##1DEADBEEF");
  r = ParseCandumpLine("(0.000001) vcan0 1ABCDEF0#01 R", "t");  // python-can adds R/T
  EXPECT_EQ(r.frame.flags, c::kCanFlagExtended);
  EXPECT_EQ(r.frame.id, 0x1ABCDEF0u);
  EXPECT_EQ(r.time_us, 1);
  r = ParseCandumpLine("(1.5) can0 7FF#R", "t");
  EXPECT_EQ(r.frame.flags, c::kCanFlagRemote);
  EXPECT_EQ(r.time_us, 1500000);
  r = ParseCandumpLine("(1.0) can0 20000004#0004000000000000", "t");
  EXPECT_EQ(r.frame.flags, c::kCanFlagError);
  EXPECT_EQ(r.frame.id, 0x4u);  // CAN_ERR_CRTL
  EXPECT_EQ(FormatCandumpFrame(r.frame), "20000004#0004000000000000");
}

TEST(CandumpLine, BadLinesNameTheColumn) {
  auto error = [](const std::string& line) {
    try {
      ParseCandumpLine(line, "x.log:7");
    } catch (const datasets::InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("1436509052.249713 can0 123#00"), "x.log:7:1: expected '(' and a timestamp");
  EXPECT_EQ(error("(1.0) can0 12#00"),
            "x.log:7:12: identifier '12': expected 3 (standard) or 8 (extended) hex digits");
  EXPECT_EQ(error("(1.0) can0 123#0"), "x.log:7:16: odd number of data hex digits");
  EXPECT_EQ(error("(1.0) can0 123#000000000000000000"),
            "x.log:7:16: 9 data bytes: not a valid classic CAN length");
  EXPECT_EQ(error("(1.0) can0 123##1" + std::string(22, '0')),
            "x.log:7:18: 11 data bytes: not a valid CAN FD length");
  EXPECT_EQ(error("(1.0) can0 123#ZZ"), "x.log:7:16: data is not hexadecimal");
}

// A recorded push on the loopback bus, FD or classic.
struct RecordedPush {
  explicit RecordedPush(bool fd) {
    c::CanReceiverConfig config;
    config.node_id = 2;
    config.schema_id = c::kParameterSchemaVersion;
    rx = std::make_unique<c::CanReceiver>(config, &hooks, &flash->flash);
    const std::vector<uint8_t> first = BlockBytes(c::MakeDefaultParameterBlock());
    rx->InstallActive(first.data(), static_cast<uint32_t>(first.size()), 0);
    bus = std::make_unique<LoopbackBus>(rx.get(), LoopbackOptions{});
    recorder = std::make_unique<RecordingTransport>(bus.get(), "can0", kStartEpochUs);
    block = c::MakeDefaultParameterBlock();
    block.admittance.feedback_gain_k = 0.6f;
    block.generation = 1;
    c::SealParameterBlock(&block);
    options.node = 2;
    options.fd = fd;
    CanHost host(recorder.get(), options);
    result = host.Push(BlockBytes(block), c::kParameterSchemaVersion, 1);
  }
  // Always at a safe instant (standstill): the commit is applied at once.
  class Standstill final : public c::CanDeviceHooks {
   public:
    uint32_t ValidateImage(const uint8_t* image, uint32_t size) override {
      return c::ParameterImageVerdict(image, size);
    }
    bool IsSafeInstant() override { return true; }
    void ApplyImage(const uint8_t*, uint32_t) override {}
  } hooks;
  std::unique_ptr<c::CanSlotMemory> flash = std::make_unique<c::CanSlotMemory>();
  std::unique_ptr<c::CanReceiver> rx;
  std::unique_ptr<LoopbackBus> bus;
  std::unique_ptr<RecordingTransport> recorder;
  c::ParameterBlock block;
  CanHostOptions options;
  PushResult result;
};

TEST(CandumpInterop, PythonCanReadsTheLogAnkletuneWrites) {
  if (!HavePythonCan()) GTEST_SKIP() << "/usr/bin/python3 lacks python-can (apt install python3-can)";
  const fs::path dir = TempDir("py_reads");
  RecordedPush push(true);
  ASSERT_EQ(push.result.verdict, PushVerdict::kApplied) << push.result.message;
  const fs::path log = dir / "push.log";
  push.recorder->Save(log);
  const fs::path out = dir / "decoded.txt";
  const std::string script =
      "import can, sys\n"
      "with open(sys.argv[2], 'w') as out:\n"
      "    for m in can.CanutilsLogReader(sys.argv[1]):\n"
      "        out.write('%d %X %d %d %d %s\\n' % (round(m.timestamp * 1e6), m.arbitration_id,\n"
      "                  m.is_fd, m.is_extended_id, m.bitrate_switch, m.data.hex()))\n";
  std::ofstream(dir / "read.py") << script;
  ASSERT_EQ(std::system(("/usr/bin/python3 " + (dir / "read.py").string() + " " + log.string() +
                         " " + out.string())
                            .c_str()),
            0);
  std::istringstream decoded(datasets::ReadFile(out));
  std::string line;
  size_t n = 0;
  const std::vector<CandumpRecord>& records = push.recorder->records();
  while (std::getline(decoded, line)) {
    ASSERT_LT(n, records.size());
    const CandumpRecord& r = records[n++];
    std::string hex;
    char buf[4];
    for (int i = 0; i < r.frame.len; ++i) {
      std::snprintf(buf, sizeof buf, "%02x", r.frame.data[i]);
      hex += buf;
    }
    char expect[256];
    std::snprintf(expect, sizeof expect, "%lld %X %d %d %d %s", static_cast<long long>(r.time_us),
                  r.frame.id, (r.frame.flags & c::kCanFlagFd) ? 1 : 0,
                  (r.frame.flags & c::kCanFlagExtended) ? 1 : 0,
                  (r.frame.flags & c::kCanFlagBrs) ? 1 : 0, hex.c_str());
    ASSERT_EQ(line, expect) << "frame " << n;
  }
  EXPECT_EQ(n, records.size());
  EXPECT_GT(n, 200u);  // 12.6 KiB in 63-byte segments plus the commands
}

TEST(CandumpInterop, AnkletuneReadsTheLogPythonCanWrites) {
  if (!HavePythonCan()) GTEST_SKIP() << "/usr/bin/python3 lacks python-can (apt install python3-can)";
  const fs::path dir = TempDir("we_read");
  const fs::path log = dir / "python.log";
  const std::string script =
      "import can, sys\n"
      "w = can.io.CanutilsLogWriter(sys.argv[1], channel='vcan0')\n"
      "w.on_message_received(can.Message(timestamp=1700000000.5, arbitration_id=0x605,\n"
      "    is_extended_id=False, data=bytes([0x15, 1, 0, 0, 0, 0, 0, 0])))\n"
      "w.on_message_received(can.Message(timestamp=1700000000.501, arbitration_id=0x1234567,\n"
      "    is_extended_id=True, data=b'\\xde\\xad'))\n"
      "w.on_message_received(can.Message(timestamp=1700000000.502, arbitration_id=0x685,\n"
      "    is_extended_id=False, is_fd=True, bitrate_switch=True, data=bytes(range(64))))\n"
      "w.on_message_received(can.Message(timestamp=1700000000.503, arbitration_id=0x123,\n"
      "    is_extended_id=False, is_remote_frame=True, dlc=0))\n"
      "w.stop()\n";
  std::ofstream(dir / "write.py") << script;
  ASSERT_EQ(std::system(("/usr/bin/python3 " + (dir / "write.py").string() + " " + log.string())
                            .c_str()),
            0);
  const std::vector<CandumpRecord> r = ReadCandumpLog(log);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].time_us, 1700000000500000);
  EXPECT_EQ(r[0].iface, "vcan0");
  EXPECT_EQ(FormatCandumpFrame(r[0].frame), "605#1501000000000000");
  EXPECT_EQ(r[1].time_us, 1700000000501000);
  EXPECT_EQ(FormatCandumpFrame(r[1].frame), "01234567#DEAD");
  EXPECT_EQ(r[1].frame.flags, c::kCanFlagExtended);
  EXPECT_EQ(r[2].frame.len, 64);
  EXPECT_EQ(r[2].frame.flags, c::kCanFlagFd | c::kCanFlagBrs);
  EXPECT_EQ(r[2].frame.data[63], 63);
  EXPECT_EQ(r[3].frame.flags, c::kCanFlagRemote);
}

TEST(CandumpReplay, ReplayReproducesThePushAndCatchesDivergence) {
  const fs::path dir = TempDir("replay");
  RecordedPush push(false);
  ASSERT_EQ(push.result.verdict, PushVerdict::kApplied) << push.result.message;
  const fs::path log = dir / "push.log";
  push.recorder->Save(log);

  ReplayTransport replay(ReadCandumpLog(log), log.string());
  CanHost host(&replay, push.options);
  const PushResult again = host.Push(BlockBytes(push.block), c::kParameterSchemaVersion, 1);
  EXPECT_EQ(again.verdict, PushVerdict::kApplied) << again.message;
  EXPECT_TRUE(replay.finished());
  EXPECT_EQ(again.frames_sent, push.result.frames_sent);

  // Another set does not match the recorded session.
  c::ParameterBlock other = push.block;
  other.admittance.feedback_gain_k = 0.7f;
  c::SealParameterBlock(&other);
  ReplayTransport replay2(ReadCandumpLog(log), log.string());
  CanHost host2(&replay2, push.options);
  // The push still ends in a verdict (the bus failed before COMMIT: the
  // replayed device cannot have applied it).
  const PushResult diverged = host2.Push(BlockBytes(other), c::kParameterSchemaVersion, 1);
  EXPECT_EQ(diverged.verdict, PushVerdict::kNotApplied) << diverged.message;
  EXPECT_NE(diverged.message.find("replay diverged"), std::string::npos) << diverged.message;
}

}  // namespace
}  // namespace ankletune::deploy
