// The CAN receiver bound to the real ProsthesisController: a committed
// parameter block is applied only at the controller's safe instant
// (standstill with the foot unloaded), and a block the device validator
// refuses never gets staged.
#include <gtest/gtest.h>

#include <cmath>
#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

#include "controllers/can_parameter_hooks.h"
#include "controllers/can_protocol.h"
#include "controllers/can_receiver.h"
#include "controllers/lut.h"
#include "controllers/parameter_block.h"
#include "controllers/prosthesis_controller.h"

namespace ankletune::controllers {
namespace {

constexpr uint8_t kNode = 1;
constexpr float kPeriodS = 0.001f;
constexpr float kLoadedMomentNm = 10.0f;  // well above swap_moment_max_nm = 5

std::vector<uint8_t> Bytes(const ParameterBlock& b) {
  std::vector<uint8_t> v(sizeof b);
  std::memcpy(v.data(), &b, sizeof b);
  return v;
}

// Streams `image` to the receiver over classic frames; returns END's answer.
CanFrame Transfer(CanReceiver* rx, const std::vector<uint8_t>& image, uint8_t token) {
  std::vector<uint8_t> s(kCanEnvelopeBytes + image.size());
  const uint32_t id = CanImageId(image.data(), static_cast<uint32_t>(image.size()));
  EncodeEnvelope({kParameterSchemaVersion, 0, 0xFFFFFFFF, 1, static_cast<uint32_t>(image.size()), id},
                 s.data());
  std::memcpy(s.data() + kCanEnvelopeBytes, image.data(), image.size());
  const uint32_t n = static_cast<uint32_t>((s.size() + 6) / 7);
  CanFrame f;
  rx->HandleFrame(MakeInitiate(kNode, false, token, static_cast<uint32_t>(s.size())), 0);
  uint32_t block = 1;
  while (rx->PopTx(&f)) block = f.data[2];  // the device's block size
  // Blocks of that many segments, each closed by BLOCK_END.
  for (uint32_t first = 0; first < n; first += block) {
    const uint32_t end = std::min(n, first + block);
    for (uint32_t i = first; i < end; ++i) {
      const uint32_t count = std::min<uint32_t>(7, static_cast<uint32_t>(s.size()) - 7 * i);
      rx->HandleFrame(MakeSegment(kNode, false, i, i + 1 == n, s.data() + 7 * i,
                                  static_cast<uint8_t>(count)),
                      0);
    }
    const size_t bytes = std::min<size_t>(s.size(), 7u * end);
    rx->HandleFrame(MakeBlockEnd(kNode, false, token, static_cast<uint16_t>(end),
                                 Crc32Update(0, s.data(), bytes)),
                    0);
    while (rx->PopTx(&f)) {
    }
  }
  rx->HandleFrame(MakeEnd(kNode, false, token, id), 0);
  CanFrame answer{};
  rx->PopTx(&answer);
  return answer;
}

// A standstill sample with the ankle moment LUT1(x, q) near `moment_nm`.
SensorSample Sample(const ParameterBlock& b, float moment_nm) {
  const float x = 0.5f * (b.lut1.x.min + AxisMax(b.lut1.x));
  float best_q = b.lut1.y.min;
  float best_err = 1e9f;
  for (int i = 0; i <= 400; ++i) {
    const float q = b.limits.ankle_angle_min_rad +
                    (b.limits.ankle_angle_max_rad - b.limits.ankle_angle_min_rad) * static_cast<float>(i) / 400.0f;
    const float err = std::fabs(Evaluate(b.lut1, x, q).value - moment_nm);
    if (err < best_err) {
      best_err = err;
      best_q = q;
    }
  }
  return SensorSample{best_q, x, 0.0f};
}

TEST(CanParameterHooks, CommitWaitsForTheControllersSafeInstant) {
  auto controller = std::make_unique<ProsthesisController>();
  const ParameterBlock initial = MakeDefaultParameterBlock();
  ASSERT_EQ(controller->Init(initial, ControllerMode::kTibia), ParameterFault::kNone);
  CanParameterHooks hooks(controller.get());
  CanReceiverConfig config;
  config.node_id = kNode;
  config.schema_id = kParameterSchemaVersion;
  auto flash = std::make_unique<CanSlotMemory>();
  auto rx = std::make_unique<CanReceiver>(config, &hooks, &flash->flash);
  const std::vector<uint8_t> first = Bytes(initial);
  ASSERT_TRUE(rx->InstallActive(first.data(), static_cast<uint32_t>(first.size()), 0));

  ParameterBlock next = initial;
  next.admittance.feedback_gain_k = 0.6f;
  next.generation = 1;
  SealParameterBlock(&next);
  const CanFrame end = Transfer(rx.get(), Bytes(next), 3);
  ASSERT_EQ(end.data[0], static_cast<uint8_t>(CanCommand::kEndAck));

  const SensorSample loaded = Sample(initial, kLoadedMomentNm);
  const SensorSample unloaded = Sample(initial, 0.0f);
  uint32_t t_ms = 0;
  auto run = [&](const SensorSample& s, int steps) {
    for (int i = 0; i < steps; ++i) {
      const ControlOutput out = controller->Step(s, kPeriodS);
      rx->Poll(++t_ms);
      (void)out;
    }
  };
  // Standing still but loaded (|M| ~ 10 N·m): not a safe instant.
  run(loaded, 700);
  ASSERT_GT(std::fabs(controller->state().last_good_moment_nm), 5.0f);
  EXPECT_FALSE(controller->IsSafeInstant());
  rx->HandleFrame(MakeCommit(kNode, false, next.crc32), t_ms);
  CanFrame ack{};
  ASSERT_TRUE(rx->PopTx(&ack));
  EXPECT_EQ(ack.data[1], kCanCommitPending);
  run(loaded, 700);
  EXPECT_TRUE(rx->commit_pending());
  EXPECT_EQ(controller->active_parameters().generation, 0u);
  // Unloaded standstill: safe; the receiver hands the block over and the
  // controller applies it whole at its next step.
  run(unloaded, 700);
  EXPECT_FALSE(rx->commit_pending());
  EXPECT_EQ(rx->active().generation, 1u);
  EXPECT_EQ(hooks.last_swap_result(), ParameterFault::kNone);
  EXPECT_EQ(std::memcmp(&controller->active_parameters(), &next, sizeof next), 0);
}

TEST(CanParameterHooks, ValidatorRefusalNamesTheFault) {
  ParameterBlock bad = MakeDefaultParameterBlock();
  bad.admittance.k_d_nm_per_rad = 1.0f;  // below 4 N·m/deg
  SealParameterBlock(&bad);
  const std::vector<uint8_t> b = Bytes(bad);
  EXPECT_EQ(ParameterImageVerdict(b.data(), static_cast<uint32_t>(b.size())),
            static_cast<uint32_t>(CanAbortCode::kValidationBase) +
                static_cast<uint32_t>(ParameterFault::kKdOutOfRange));
  EXPECT_EQ(ParameterImageVerdict(b.data(), 100),
            static_cast<uint32_t>(CanAbortCode::kLengthMismatch));
  const std::vector<uint8_t> good = Bytes(MakeDefaultParameterBlock());
  EXPECT_EQ(ParameterImageVerdict(good.data(), static_cast<uint32_t>(good.size())), 0u);
}

}  // namespace
}  // namespace ankletune::controllers
