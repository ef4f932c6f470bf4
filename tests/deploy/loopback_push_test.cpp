// Acceptance of the transactional push (issue 10): randomised pushes through
// the simulated loopback bus with frame loss, corruption, reordering,
// duplication, delays and device resets. After every push the device holds
// either its previous set or the complete new one, byte for byte, and the
// host's verdict says which.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "controllers/can_parameter_hooks.h"
#include "controllers/can_receiver.h"
#include "controllers/parameter_block.h"
#include "deploy/can_host.h"
#include "deploy/loopback_bus.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;

constexpr double kStridePeriodS = 1.2;
constexpr double kSwingStart = 0.62;  // gait fraction where swing begins
constexpr double kSwingEnd = 0.95;
constexpr uint32_t kFirmwareVersion = 0x00010200;

// A device whose safe instants follow a walking gait: only during swing.
class GaitDevice final : public c::CanDeviceHooks {
 public:
  uint32_t ValidateImage(const uint8_t* image, uint32_t size) override {
    return c::ParameterImageVerdict(image, size);
  }
  bool IsSafeInstant() override { return safe_; }
  void ApplyImage(const uint8_t* image, uint32_t size) override {
    applied_.assign(image, image + size);
    ++applications_;
  }
  void SetTime(int64_t now_us) {
    const double phase = std::fmod(static_cast<double>(now_us) * 1e-6, kStridePeriodS) /
                         kStridePeriodS;
    safe_ = phase >= kSwingStart && phase < kSwingEnd;
  }
  std::vector<uint8_t> applied_;
  int applications_ = 0;

 private:
  bool safe_ = false;
};

std::vector<uint8_t> Bytes(const c::ParameterBlock& b) {
  std::vector<uint8_t> v(sizeof b);
  std::memcpy(v.data(), &b, sizeof b);
  return v;
}

c::ParameterBlock RandomBlock(std::mt19937_64* rng, uint32_t generation) {
  c::ParameterBlock b = c::MakeDefaultParameterBlock();
  std::uniform_real_distribution<float> kd_deg(5.0f, 25.0f);
  std::uniform_real_distribution<float> gain(0.2f, 0.8f);
  std::uniform_real_distribution<float> bump(0.0f, 0.5f);
  b.admittance.k_d_nm_per_rad = kd_deg(*rng) * c::kNmPerDegInNmPerRad;
  b.admittance.feedback_gain_k = gain(*rng);
  // Shift LUT1 (stays finite, axes unchanged) so images differ throughout.
  const float shift = bump(*rng);
  for (float& v : b.lut1.values) v += shift;
  b.parameter_set_id = generation * 7u + 1u;
  b.generation = generation;
  c::SealParameterBlock(&b);
  return b;
}

struct Rig {
  explicit Rig(const LoopbackOptions& options)
      : rx(Config(), &device, &flash.flash), bus(&rx, options) {
    bus.set_on_poll([this](int64_t now_us) { device.SetTime(now_us); });
  }
  static c::CanReceiverConfig Config() {
    c::CanReceiverConfig config;
    config.node_id = 5;
    config.schema_id = c::kParameterSchemaVersion;
    config.firmware_version = kFirmwareVersion;
    config.timeout_ms = 300;
    return config;
  }
  GaitDevice device;
  c::CanSlotMemory flash;
  c::CanReceiver rx;
  LoopbackBus bus;
};

CanHostOptions HostOptions(bool fd) {
  CanHostOptions o;
  o.node = 5;
  o.fd = fd;
  o.firmware_min = 0x00010000;
  o.firmware_max = 0x0001FFFF;
  o.response_timeout_us = 5000;  // the simulated device answers within 0.2 ms
  return o;
}

TEST(LoopbackPush, CleanBusAppliesAtASafeInstant) {
  LoopbackOptions options;
  auto rig = std::make_unique<Rig>(options);
  const c::ParameterBlock first = c::MakeDefaultParameterBlock();
  const std::vector<uint8_t> first_bytes = Bytes(first);
  ASSERT_TRUE(rig->rx.InstallActive(first_bytes.data(), static_cast<uint32_t>(first_bytes.size()), 0));
  std::mt19937_64 rng(11);
  const c::ParameterBlock next = RandomBlock(&rng, 1);
  const std::vector<uint8_t> next_bytes = Bytes(next);
  CanHost host(&rig->bus, HostOptions(false));
  const PushResult r = host.Push(next_bytes, c::kParameterSchemaVersion, 1);
  EXPECT_EQ(r.verdict, PushVerdict::kApplied) << r.message;
  EXPECT_EQ(r.transfers, 1);
  const c::CanSlot& active = rig->rx.active();
  ASSERT_EQ(active.size, next_bytes.size());
  EXPECT_EQ(std::memcmp(active.image, next_bytes.data(), next_bytes.size()), 0);
  EXPECT_EQ(rig->device.applied_, next_bytes);
  // The swap happened inside a swing window.
  EXPECT_EQ(r.after.active_generation, 1u);
  EXPECT_TRUE(r.after.previous_valid());
  EXPECT_EQ(r.after.previous_crc32, first.crc32);  // images are named by their seal
  EXPECT_EQ(r.after.active_crc32, next.crc32);
  EXPECT_NE(next.crc32, first.crc32);
  // Without faults every segment is sent exactly once.
  const uint32_t stream = static_cast<uint32_t>(next_bytes.size()) + c::kCanEnvelopeBytes;
  EXPECT_EQ(r.segments_sent, (stream + 6) / 7);

  // Rollback restores the first set.
  const PushResult back = host.Rollback();
  EXPECT_EQ(back.verdict, PushVerdict::kApplied) << back.message;
  EXPECT_EQ(std::memcmp(rig->rx.active().image, first_bytes.data(), first_bytes.size()), 0);
}

TEST(LoopbackPush, DeviceRefusalIsReportedWithItsReason) {
  LoopbackOptions options;
  auto rig = std::make_unique<Rig>(options);
  const std::vector<uint8_t> first = Bytes(c::MakeDefaultParameterBlock());
  ASSERT_TRUE(rig->rx.InstallActive(first.data(), static_cast<uint32_t>(first.size()), 0));
  std::mt19937_64 rng(12);
  const std::vector<uint8_t> next = Bytes(RandomBlock(&rng, 3));
  CanHost host(&rig->bus, HostOptions(true));
  // Wrong schema id in the envelope: refused once the envelope is verified.
  PushResult r = host.Push(next, c::kParameterSchemaVersion + 1, 3);
  EXPECT_EQ(r.verdict, PushVerdict::kNotApplied);
  EXPECT_TRUE(r.refused);
  EXPECT_EQ(r.abort_code, static_cast<uint32_t>(c::CanAbortCode::kSchemaMismatch));
  EXPECT_NE(r.message.find("device refused: parameter schema does not match"), std::string::npos)
      << r.message;
  EXPECT_EQ(std::memcmp(rig->rx.active().image, first.data(), first.size()), 0);

  // An image the device validator refuses (LUT3 not monotone).
  c::ParameterBlock bad = RandomBlock(&rng, 4);
  bad.lut3.values[1] = bad.lut3.values[0] - 1.0f;
  c::SealParameterBlock(&bad);
  ASSERT_NE(c::ValidateParameterBlock(bad), c::ParameterFault::kNone);
  r = host.Push(Bytes(bad), c::kParameterSchemaVersion, 4);
  EXPECT_EQ(r.verdict, PushVerdict::kNotApplied);
  EXPECT_TRUE(r.refused);
  EXPECT_NE(r.message.find("rejected by the device validator"), std::string::npos) << r.message;
  EXPECT_EQ(std::memcmp(rig->rx.active().image, first.data(), first.size()), 0);
}

TEST(LoopbackPush, SilentNodeIsReportedAsNoAnswer) {
  LoopbackOptions options;
  auto rig = std::make_unique<Rig>(options);
  CanHostOptions o = HostOptions(false);
  o.node = 9;  // nobody listens there
  o.command_retries = 2;
  CanHost host(&rig->bus, o);
  const PushResult r = host.Push(Bytes(c::MakeDefaultParameterBlock()), 1, 1);
  EXPECT_EQ(r.verdict, PushVerdict::kNotApplied);
  EXPECT_NE(r.message.find("no answer from node 9"), std::string::npos) << r.message;
}

// The acceptance run: 1000 pushes, 10 % loss, 1 % corruption, reordering,
// duplicates, delays, occasional device resets.
TEST(LoopbackPush, ThousandFaultyPushesNeverLeaveAMix) {
  constexpr int kPushes = 1000;
  constexpr double kMinAppliedFraction = 0.98;  // of the pushes that can succeed
  LoopbackOptions options;
  options.seed = 20261213;
  options.faults.drop = 0.10;
  options.faults.corrupt = 0.01;
  options.faults.reorder = 0.02;
  options.faults.duplicate = 0.01;
  options.faults.delay = 0.002;
  options.faults.device_reset = 2e-5;
  auto rig = std::make_unique<Rig>(options);
  std::vector<uint8_t> current = Bytes(c::MakeDefaultParameterBlock());
  ASSERT_TRUE(rig->rx.InstallActive(current.data(), static_cast<uint32_t>(current.size()), 0));
  std::mt19937_64 rng(7);
  int applied = 0;
  int not_applied = 0;
  int unknown = 0;
  int hurried_pushes = 0;
  for (int i = 0; i < kPushes; ++i) {
    const bool fd = (i % 4) != 0;  // a quarter over classic CAN (7-byte segments)
    const uint32_t generation = static_cast<uint32_t>(i + 1);
    c::ParameterBlock block = RandomBlock(&rng, generation);
    const bool invalid = i % 25 == 24;  // the device validator must refuse these
    if (invalid) {
      block.admittance.k_d_nm_per_rad = -1.0f;
      c::SealParameterBlock(&block);
    }
    const std::vector<uint8_t> next = Bytes(block);
    CanHostOptions host_options = HostOptions(fd);
    // Some pushes may not wait for a whole stride: their commit can be
    // cancelled before a safe instant comes.
    const bool hurried = i % 10 == 3;
    if (hurried) host_options.commit_timeout_us = 150'000;
    CanHost host(&rig->bus, host_options);
    const PushResult r = host.Push(next, c::kParameterSchemaVersion, generation);
    const c::CanSlot& active = rig->rx.active();
    const bool holds_new = active.size == next.size() &&
                           std::memcmp(active.image, next.data(), next.size()) == 0;
    const bool holds_old = active.size == current.size() &&
                           std::memcmp(active.image, current.data(), current.size()) == 0;
    ASSERT_TRUE(holds_new || holds_old) << "push " << i << ": device holds a mix";
    ASSERT_FALSE(rig->rx.commit_pending()) << "push " << i;
    // What the controller runs is what the slot says.
    ASSERT_EQ(rig->device.applied_, holds_new ? next : current) << "push " << i;
    if (invalid) {
      ASSERT_EQ(r.verdict, PushVerdict::kNotApplied) << "push " << i << ": " << r.message;
      ASSERT_TRUE(r.refused) << "push " << i << ": " << r.message;
    }
    if (hurried) ++hurried_pushes;
    switch (r.verdict) {
      case PushVerdict::kApplied:
        ASSERT_TRUE(holds_new) << "push " << i << ": host says applied, device kept the old set";
        ++applied;
        current = next;
        break;
      case PushVerdict::kNotApplied:
        ASSERT_TRUE(holds_old) << "push " << i << ": host says not applied, device changed: "
                               << r.message;
        ++not_applied;
        break;
      case PushVerdict::kUnknown:
        ++unknown;
        if (holds_new) current = next;
        break;
    }
  }
  const LoopbackStats& s = rig->bus.stats();
  std::printf("pushes %d: applied %d, not applied %d, unknown %d; frames %llu, dropped %llu, "
              "corrupted %llu, reordered %llu, duplicated %llu, delayed %llu, device resets "
              "%llu, simulated %.1f s\n",
              kPushes, applied, not_applied, unknown,
              static_cast<unsigned long long>(s.frames_on_bus),
              static_cast<unsigned long long>(s.dropped),
              static_cast<unsigned long long>(s.corrupted),
              static_cast<unsigned long long>(s.reordered),
              static_cast<unsigned long long>(s.duplicated),
              static_cast<unsigned long long>(s.delayed),
              static_cast<unsigned long long>(s.device_resets),
              static_cast<double>(rig->bus.now_ns()) * 1e-9);
  EXPECT_EQ(unknown, 0);
  constexpr int kInvalid = kPushes / 25;
  EXPECT_GE(not_applied, kInvalid);
  // Cancelled hurried commits are the only other reason to keep a set.
  EXPECT_LE(not_applied, kInvalid + hurried_pushes);
  EXPECT_GE(applied, static_cast<int>(kMinAppliedFraction * (kPushes - kInvalid - hurried_pushes)));
  EXPECT_GT(s.device_resets, 10u);
  EXPECT_GT(s.corrupted, 1000u);
}

}  // namespace
}  // namespace ankletune::deploy
