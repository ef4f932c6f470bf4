// The device-side receiver driven frame by frame: block verification and
// rewind, in-order segments, the stall timeout, envelope checks, commit at
// a safe instant only, A/B rollback, power cycles. CRCs are computed by a
// bitwise reference CRC-32 written here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <vector>

#include "controllers/can_protocol.h"
#include "controllers/can_receiver.h"

namespace ankletune::controllers {
namespace {

constexpr uint8_t kNode = 3;
constexpr uint16_t kSchema = 1;
constexpr uint32_t kFirmware = 0x00010203;
constexpr uint32_t kTimeoutMs = 200;
constexpr uint32_t kImageBytes = 100;

// Bitwise CRC-32/IEEE, init/xorout 0xFFFFFFFF (independent of Crc32()).
uint32_t RefCrc(const std::vector<uint8_t>& v, size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= v[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

class FakeHooks final : public CanDeviceHooks {
 public:
  uint32_t ValidateImage(const uint8_t* image, uint32_t size) override {
    if (size != kImageBytes) return static_cast<uint32_t>(CanAbortCode::kLengthMismatch);
    // Pretend fault 4 (out of range) when the first byte is 0xFF.
    return image[0] == 0xFF ? static_cast<uint32_t>(CanAbortCode::kValidationBase) + 4 : 0;
  }
  bool IsSafeInstant() override { return safe; }
  void ApplyImage(const uint8_t* image, uint32_t size) override {
    applied.assign(image, image + size);
  }
  bool safe = false;
  std::vector<uint8_t> applied;
};

// Images end with their seal: CRC-32 of the bytes before it, little-endian.
void Seal(std::vector<uint8_t>* v) {
  const uint32_t crc = RefCrc(*v, v->size() - 4);
  for (int i = 0; i < 4; ++i) (*v)[v->size() - 4 + i] = static_cast<uint8_t>(crc >> (8 * i));
}

// The image id the protocol uses: the seal.
uint32_t Id(const std::vector<uint8_t>& v) { return RefCrc(v, v.size() - 4); }

std::vector<uint8_t> Image(uint8_t seed) {
  std::vector<uint8_t> v(kImageBytes);
  for (uint32_t i = 0; i < kImageBytes; ++i) v[i] = static_cast<uint8_t>(seed + 3 * i);
  Seal(&v);
  return v;
}

std::vector<uint8_t> Stream(const std::vector<uint8_t>& image, uint16_t schema, uint32_t gen) {
  std::vector<uint8_t> s(kCanEnvelopeBytes + image.size());
  CanEnvelope e{schema, 0x00010000, 0x0001FFFF, gen, static_cast<uint32_t>(image.size()),
                Id(image)};
  EncodeEnvelope(e, s.data());
  std::copy(image.begin(), image.end(), s.begin() + kCanEnvelopeBytes);
  return s;
}

class ReceiverTest : public ::testing::Test {
 protected:
  void SetUp() override {
    CanReceiverConfig c;
    c.node_id = kNode;
    c.schema_id = kSchema;
    c.firmware_version = kFirmware;
    c.timeout_ms = kTimeoutMs;
    rx = std::make_unique<CanReceiver>(c, &hooks, &flash->flash);
    base = Image(1);
    ASSERT_TRUE(rx->InstallActive(base.data(), kImageBytes, 0));
  }
  std::vector<CanFrame> Drain() {
    std::vector<CanFrame> out;
    CanFrame f;
    while (rx->PopTx(&f)) out.push_back(f);
    return out;
  }
  CanFrame One() {
    std::vector<CanFrame> v = Drain();
    EXPECT_EQ(v.size(), 1u);
    return v.empty() ? CanFrame{} : v[0];
  }
  void SendSegments(const std::vector<uint8_t>& s, uint32_t from, uint32_t to, uint32_t now) {
    const uint32_t n = static_cast<uint32_t>((s.size() + 6) / 7);
    for (uint32_t i = from; i < to; ++i) {
      const uint32_t count = std::min<uint32_t>(7, static_cast<uint32_t>(s.size()) - 7 * i);
      rx->HandleFrame(MakeSegment(kNode, false, i, i + 1 == n, s.data() + 7 * i,
                                  static_cast<uint8_t>(count)),
                      now);
    }
  }
  // Full transfer of `s` (classic), returns the END answer.
  CanFrame Transfer(const std::vector<uint8_t>& s, uint8_t token, uint32_t now = 0) {
    const uint32_t n = static_cast<uint32_t>((s.size() + 6) / 7);
    rx->HandleFrame(MakeInitiate(kNode, false, token, static_cast<uint32_t>(s.size())), now);
    Drain();
    SendSegments(s, 0, n, now);
    rx->HandleFrame(MakeBlockEnd(kNode, false, token, static_cast<uint16_t>(n), RefCrc(s, s.size())),
                    now);
    Drain();
    const std::vector<uint8_t> image(s.begin() + kCanEnvelopeBytes, s.end());
    rx->HandleFrame(MakeEnd(kNode, false, token, Id(image)), now);
    return One();
  }
  FakeHooks hooks;
  std::unique_ptr<CanSlotMemory> flash = std::make_unique<CanSlotMemory>();
  std::unique_ptr<CanReceiver> rx;
  std::vector<uint8_t> base;
};

TEST_F(ReceiverTest, CompleteTransferStagesThenCommitsAtSafeInstant) {
  const std::vector<uint8_t> image = Image(9);
  const std::vector<uint8_t> s = Stream(image, kSchema, 4);
  const uint32_t n = static_cast<uint32_t>((s.size() + 6) / 7);  // 132 bytes -> 19 segments
  ASSERT_EQ(n, 19u);
  rx->HandleFrame(MakeInitiate(kNode, false, 7, static_cast<uint32_t>(s.size())), 0);
  CanFrame ack = One();
  EXPECT_EQ(ack.id, 0x583u);
  EXPECT_EQ(ack.data[0], 0x90);
  EXPECT_EQ(ack.data[2], 127);
  EXPECT_EQ(GetU32(ack.data + 4), kCanSlotCapacityBytes + kCanEnvelopeBytes);
  // First block: 10 segments, BLOCK_END with the running CRC of 70 bytes.
  SendSegments(s, 0, 10, 1);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 7, 10, RefCrc(s, 70)), 1);
  ack = One();
  EXPECT_EQ(ack.data[0], 0xA0);
  EXPECT_EQ(ack.data[2] | (ack.data[3] << 8), 10);
  EXPECT_EQ(GetU32(ack.data + 4), RefCrc(s, 70));
  SendSegments(s, 10, n, 2);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 7, static_cast<uint16_t>(n), RefCrc(s, s.size())), 2);
  ack = One();
  EXPECT_EQ(ack.data[2], n);
  const uint32_t image_crc = Id(image);
  rx->HandleFrame(MakeEnd(kNode, false, 7, image_crc), 3);
  ack = One();
  EXPECT_EQ(ack.data[0], 0x91);
  EXPECT_EQ(ack.data[1], 1);  // staged in slot B
  EXPECT_EQ(GetU32(ack.data + 4), image_crc);
  EXPECT_EQ(rx->slot(1).state, CanSlotState::kStaged);
  // Active unchanged until the commit is honoured.
  EXPECT_EQ(rx->active_index(), 0);
  rx->HandleFrame(MakeCommit(kNode, false, image_crc), 4);
  ack = One();
  EXPECT_EQ(ack.data[0], 0x94);
  EXPECT_EQ(ack.data[1], kCanCommitPending);
  rx->Poll(5);
  EXPECT_EQ(rx->active_index(), 0);  // still stance: not safe
  hooks.safe = true;
  rx->Poll(6);
  EXPECT_EQ(rx->active_index(), 1);
  EXPECT_EQ(hooks.applied, image);
  EXPECT_EQ(rx->active().generation, 4u);
  EXPECT_EQ(rx->slot(0).state, CanSlotState::kPrevious);
  rx->HandleFrame(MakeRead(kNode, false, CanReadSelector::kActiveCrc), 7);
  ack = One();
  EXPECT_EQ(GetU32(ack.data + 4), image_crc);
  EXPECT_EQ(ack.data[2] & kCanReadFlagPreviousValid, kCanReadFlagPreviousValid);
}

TEST_F(ReceiverTest, CorruptedSegmentRewindsToLastVerifiedBlock) {
  const std::vector<uint8_t> s = Stream(Image(2), kSchema, 1);
  rx->HandleFrame(MakeInitiate(kNode, false, 1, static_cast<uint32_t>(s.size())), 0);
  Drain();
  SendSegments(s, 0, 8, 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 1, 8, RefCrc(s, 56)), 0);
  Drain();
  // Second block with one flipped bit in segment 10.
  std::vector<uint8_t> bad = s;
  bad.at(7 * 10 + 3) ^= 0x10;
  SendSegments(bad, 8, 16, 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 1, 16, RefCrc(s, 112)), 0);
  CanFrame ack = One();
  EXPECT_EQ(ack.data[2], 8);  // back to the verified checkpoint
  EXPECT_EQ(GetU32(ack.data + 4), RefCrc(s, 56));
  SendSegments(s, 8, 16, 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 1, 16, RefCrc(s, 112)), 0);
  ack = One();
  EXPECT_EQ(ack.data[2], 16);
  // The rest, then END: the slot in flash holds the image byte for byte
  // (the flipped bit never reached the flash, which could not set it back).
  const uint32_t n = static_cast<uint32_t>((s.size() + 6) / 7);
  SendSegments(s, 16, n, 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 1, static_cast<uint16_t>(n), RefCrc(s, s.size())), 0);
  Drain();
  const std::vector<uint8_t> image = Image(2);
  rx->HandleFrame(MakeEnd(kNode, false, 1, Id(image)), 0);
  EXPECT_EQ(One().data[0], static_cast<uint8_t>(CanCommand::kEndAck));
  EXPECT_EQ(std::memcmp(flash->bytes + kCanSlotCapacityBytes, image.data(), image.size()), 0);
}

TEST_F(ReceiverTest, SlotsAreTheFlashAndOnlyVerifiedBlocksAreProgrammed) {
  EXPECT_EQ(rx->slot(0).image, flash->bytes);
  EXPECT_EQ(rx->slot(1).image, flash->bytes + kCanSlotCapacityBytes);
  EXPECT_EQ(std::memcmp(flash->bytes, base.data(), base.size()), 0);  // the boot set
  std::memset(flash->bytes + kCanSlotCapacityBytes, 0x00, 64);
  const std::vector<uint8_t> s = Stream(Image(5), kSchema, 1);
  rx->HandleFrame(MakeInitiate(kNode, false, 1, static_cast<uint32_t>(s.size())), 0);
  Drain();
  uint8_t* staging = flash->bytes + kCanSlotCapacityBytes;
  for (uint32_t i = 0; i < kCanSlotCapacityBytes; i += 997) EXPECT_EQ(staging[i], 0xFF) << i;  // erased
  SendSegments(s, 0, 10, 0);  // 70 stream bytes: envelope + 38 image bytes
  EXPECT_EQ(staging[0], 0xFF);  // not verified yet: still in RAM
  rx->HandleFrame(MakeBlockEnd(kNode, false, 1, 10, RefCrc(s, 70)), 0);
  Drain();
  EXPECT_EQ(std::memcmp(staging, s.data() + kCanEnvelopeBytes, 70 - kCanEnvelopeBytes), 0);
  EXPECT_EQ(staging[70 - kCanEnvelopeBytes], 0xFF);
}

// A flash whose programming fails (a worn or locked part).
class RefusingFlash final : public NorFlash {
 public:
  explicit RefusingFlash(NorFlash* inner) : inner_(inner) {}
  uint32_t size_bytes() const override { return inner_->size_bytes(); }
  uint32_t sector_bytes() const override { return inner_->sector_bytes(); }
  const uint8_t* data() const override { return inner_->data(); }
  bool Erase(uint32_t offset) override { return inner_->Erase(offset); }
  bool Program(uint32_t offset, const uint8_t* b, uint32_t n) override {
    return refuse ? false : inner_->Program(offset, b, n);
  }
  bool refuse = false;

 private:
  NorFlash* inner_;
};

TEST_F(ReceiverTest, FlashFailureAbortsAndKeepsTheActiveSet) {
  RefusingFlash bad(&flash->flash);
  CanReceiverConfig c;
  c.node_id = kNode;
  c.schema_id = kSchema;
  c.firmware_version = kFirmware;
  rx = std::make_unique<CanReceiver>(c, &hooks, &bad);
  ASSERT_TRUE(rx->InstallActive(base.data(), kImageBytes, 0));
  bad.refuse = true;
  const std::vector<uint8_t> s = Stream(Image(6), kSchema, 1);
  rx->HandleFrame(MakeInitiate(kNode, false, 1, static_cast<uint32_t>(s.size())), 0);
  Drain();
  SendSegments(s, 0, 10, 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 1, 10, RefCrc(s, 70)), 0);
  const CanFrame abort = One();
  EXPECT_EQ(abort.data[0], static_cast<uint8_t>(CanCommand::kAbort));
  EXPECT_EQ(GetU32(abort.data + 4), static_cast<uint32_t>(CanAbortCode::kStorageFailed));
  EXPECT_FALSE(rx->receiving());
  EXPECT_EQ(std::memcmp(rx->active().image, base.data(), base.size()), 0);
  EXPECT_FALSE(rx->InstallActive(Image(7).data(), kImageBytes, 1));
}

TEST_F(ReceiverTest, FlashTooSmallOrOddSectorsLeaveTheReceiverOff) {
  std::vector<uint8_t> small(kCanSlotCapacityBytes);
  MemoryNorFlash too_small(small.data(), kCanSlotCapacityBytes, kNorFlashSectorBytes);
  CanReceiverConfig c;
  EXPECT_FALSE(CanReceiver(c, &hooks, &too_small).config_ok());
  MemoryNorFlash odd(flash->bytes, 3 * 6000, 6000);  // sectors do not divide a slot
  EXPECT_FALSE(CanReceiver(c, &hooks, &odd).config_ok());
  EXPECT_FALSE(CanReceiver(c, &hooks, nullptr).config_ok());
  EXPECT_TRUE(CanReceiver(c, &hooks, &flash->flash).config_ok());
}

TEST(CanReceiverFootprint, ImagesLiveInFlashNotInTheReceiver) {
  // RAM budget of the device (<= 32 KiB with the controller's 25 KiB): the
  // receiver keeps one block buffer, not the 2 x 16 KiB of its slots.
  EXPECT_LE(sizeof(CanReceiver), 2 * kCanBlockBufferBytes);
}

TEST_F(ReceiverTest, LostSegmentIsReportedAndLaterOnesIgnored) {
  const std::vector<uint8_t> s = Stream(Image(2), kSchema, 1);
  rx->HandleFrame(MakeInitiate(kNode, false, 1, static_cast<uint32_t>(s.size())), 0);
  Drain();
  SendSegments(s, 0, 5, 0);
  SendSegments(s, 6, 10, 0);  // segment 5 lost
  SendSegments(s, 3, 4, 0);   // a late duplicate
  rx->HandleFrame(MakeBlockEnd(kNode, false, 1, 10, RefCrc(s, 70)), 0);
  const CanFrame ack = One();
  EXPECT_EQ(ack.data[2], 5);
  EXPECT_EQ(GetU32(ack.data + 4), RefCrc(s, 35));
}

TEST_F(ReceiverTest, StalledTransferIsDiscardedAfterTimeout) {
  const std::vector<uint8_t> s = Stream(Image(2), kSchema, 1);
  rx->HandleFrame(MakeInitiate(kNode, false, 9, static_cast<uint32_t>(s.size())), 1000);
  Drain();
  SendSegments(s, 0, 6, 1000);
  rx->Poll(1000 + kTimeoutMs);  // exactly at the limit: kept
  EXPECT_TRUE(rx->receiving());
  rx->Poll(1000 + kTimeoutMs + 1);
  EXPECT_FALSE(rx->receiving());
  const CanFrame abort = One();
  EXPECT_EQ(abort.data[0], 0x80);
  EXPECT_EQ(abort.data[2], 9);  // the token of the discarded transfer
  EXPECT_EQ(GetU32(abort.data + 4), static_cast<uint32_t>(CanAbortCode::kTimeout));
  EXPECT_EQ(rx->slot(1).state, CanSlotState::kEmpty);
  EXPECT_EQ(rx->active_index(), 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 9, 6, RefCrc(s, 42)), 1300);
  EXPECT_EQ(GetU32(One().data + 4), static_cast<uint32_t>(CanAbortCode::kNoTransfer));
}

TEST_F(ReceiverTest, EnvelopeChecksRefuseWrongSchemaAndFirmware) {
  std::vector<uint8_t> s = Stream(Image(2), kSchema + 1, 1);
  rx->HandleFrame(MakeInitiate(kNode, false, 1, static_cast<uint32_t>(s.size())), 0);
  Drain();
  SendSegments(s, 0, 5, 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 1, 5, RefCrc(s, 35)), 0);
  CanFrame abort = One();
  EXPECT_EQ(GetU32(abort.data + 4), static_cast<uint32_t>(CanAbortCode::kSchemaMismatch));
  EXPECT_EQ(abort.data[1], 0x12);  // answers BLOCK_END
  EXPECT_FALSE(rx->receiving());

  // Firmware range [0x00020000, 0x0002FFFF] excludes 0x00010203.
  s = Stream(Image(2), kSchema, 1);
  CanEnvelope e{kSchema, 0x00020000, 0x0002FFFF, 1, kImageBytes, Id(Image(2))};
  EncodeEnvelope(e, s.data());
  rx->HandleFrame(MakeInitiate(kNode, false, 2, static_cast<uint32_t>(s.size())), 0);
  Drain();
  SendSegments(s, 0, 5, 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 2, 5, RefCrc(s, 35)), 0);
  abort = One();
  EXPECT_EQ(GetU32(abort.data + 4), static_cast<uint32_t>(CanAbortCode::kFirmwareIncompatible));

  // Too large for a slot: refused at INITIATE.
  rx->HandleFrame(MakeInitiate(kNode, false, 3, kCanSlotCapacityBytes + kCanEnvelopeBytes + 1), 0);
  abort = One();
  EXPECT_EQ(GetU32(abort.data + 4), static_cast<uint32_t>(CanAbortCode::kTooLarge));
  EXPECT_EQ(abort.data[1], 0x10);
  EXPECT_EQ(abort.data[2], 3);
}

TEST_F(ReceiverTest, ValidatorRefusalAndCrcMismatchKeepTheActiveSet) {
  std::vector<uint8_t> image = Image(2);
  image[0] = 0xFF;  // FakeHooks refuses it
  Seal(&image);
  CanFrame end = Transfer(Stream(image, kSchema, 1), 4);
  EXPECT_EQ(end.data[0], 0x80);
  EXPECT_EQ(GetU32(end.data + 4), static_cast<uint32_t>(CanAbortCode::kValidationBase) + 4);
  EXPECT_EQ(rx->slot(1).state, CanSlotState::kEmpty);
  EXPECT_EQ(rx->active_index(), 0);
  EXPECT_EQ(hooks.applied, base);

  // Envelope CRC that does not match the image bytes.
  image = Image(3);
  std::vector<uint8_t> s = Stream(image, kSchema, 1);
  CanEnvelope e{kSchema, 0, 0xFFFFFFFF, 1, kImageBytes, 0x12345678};
  EncodeEnvelope(e, s.data());
  const uint32_t n = static_cast<uint32_t>((s.size() + 6) / 7);
  rx->HandleFrame(MakeInitiate(kNode, false, 5, static_cast<uint32_t>(s.size())), 0);
  Drain();
  SendSegments(s, 0, n, 0);
  rx->HandleFrame(MakeBlockEnd(kNode, false, 5, static_cast<uint16_t>(n), RefCrc(s, s.size())), 0);
  Drain();
  rx->HandleFrame(MakeEnd(kNode, false, 5, Id(image)), 0);
  EXPECT_EQ(GetU32(One().data + 4), static_cast<uint32_t>(CanAbortCode::kCrcMismatch));
  rx->HandleFrame(MakeCommit(kNode, false, Id(image)), 0);
  EXPECT_EQ(GetU32(One().data + 4), static_cast<uint32_t>(CanAbortCode::kNothingStaged));
}

TEST_F(ReceiverTest, RollbackRestoresPreviousUntilANewPushBegins) {
  const std::vector<uint8_t> image = Image(5);
  const uint32_t crc = Id(image);
  hooks.safe = true;
  ASSERT_EQ(Transfer(Stream(image, kSchema, 2), 1).data[0], 0x91);
  rx->HandleFrame(MakeCommit(kNode, false, crc), 0);
  EXPECT_EQ(One().data[1], kCanCommitApplied);
  EXPECT_EQ(hooks.applied, image);
  // ROLLBACK names the set it restores: a wrong CRC is refused.
  rx->HandleFrame(MakeRollback(kNode, false, crc ^ 1u), 0);
  EXPECT_EQ(GetU32(One().data + 4), static_cast<uint32_t>(CanAbortCode::kNoPrevious));
  rx->HandleFrame(MakeRollback(kNode, false, Id(base)), 0);
  EXPECT_EQ(One().data[1], kCanCommitApplied);
  EXPECT_EQ(hooks.applied, base);
  EXPECT_EQ(rx->active_index(), 0);
  // And forward again (the other slot is now the previous one).
  rx->HandleFrame(MakeRollback(kNode, false, crc), 0);
  EXPECT_EQ(One().data[1], kCanCommitApplied);
  EXPECT_EQ(hooks.applied, image);
  // A new INITIATE overwrites the inactive slot: no previous any more.
  rx->HandleFrame(MakeInitiate(kNode, false, 2, kImageBytes + kCanEnvelopeBytes), 0);
  Drain();
  rx->HandleFrame(MakeRead(kNode, false, CanReadSelector::kPreviousCrc), 0);
  const CanFrame read = One();
  EXPECT_EQ(read.data[2] & kCanReadFlagPreviousValid, 0);
  EXPECT_EQ(GetU32(read.data + 4), 0u);
}

TEST_F(ReceiverTest, PowerCycleLosesTransferAndPendingCommitKeepsSlots) {
  const std::vector<uint8_t> image = Image(6);
  const uint32_t crc = Id(image);
  ASSERT_EQ(Transfer(Stream(image, kSchema, 3), 1).data[0], 0x91);
  rx->HandleFrame(MakeCommit(kNode, false, crc), 0);
  EXPECT_EQ(One().data[1], kCanCommitPending);
  rx->Reset();
  EXPECT_FALSE(rx->commit_pending());
  hooks.safe = true;
  rx->Poll(10);
  EXPECT_EQ(rx->active_index(), 0);  // the lost commit is not applied
  EXPECT_EQ(rx->slot(1).state, CanSlotState::kStaged);
  rx->HandleFrame(MakeCommit(kNode, false, crc), 11);  // the host asks again
  EXPECT_EQ(One().data[1], kCanCommitApplied);
  EXPECT_EQ(hooks.applied, image);

  // Reset mid-transfer: the half image is gone, the active set stays.
  const std::vector<uint8_t> s = Stream(Image(7), kSchema, 4);
  rx->HandleFrame(MakeInitiate(kNode, false, 8, static_cast<uint32_t>(s.size())), 20);
  Drain();
  SendSegments(s, 0, 7, 20);
  rx->Reset();
  EXPECT_FALSE(rx->receiving());
  EXPECT_EQ(rx->slot(0).state, CanSlotState::kEmpty);
  EXPECT_EQ(rx->active().crc32, crc);
}

TEST_F(ReceiverTest, ForeignAndMalformedFramesAreIgnoredOrRefused) {
  CanFrame other = MakeRead(kNode + 1, false, CanReadSelector::kActiveCrc);
  rx->HandleFrame(other, 0);
  EXPECT_TRUE(Drain().empty());
  CanFrame shortf = MakeRead(kNode, false, CanReadSelector::kActiveCrc);
  shortf.len = 4;
  rx->HandleFrame(shortf, 0);
  EXPECT_EQ(GetU32(One().data + 4), static_cast<uint32_t>(CanAbortCode::kBadCommand));
  CanFrame unknown = MakeCommit(kNode, false, 0);
  unknown.data[0] = 0x42;
  rx->HandleFrame(unknown, 0);
  EXPECT_EQ(GetU32(One().data + 4), static_cast<uint32_t>(CanAbortCode::kBadCommand));
  // INITIATE with a 63-byte segment size on a classic frame.
  CanFrame init = MakeInitiate(kNode, false, 1, 200);
  init.data[2] = 63;
  rx->HandleFrame(init, 0);
  EXPECT_EQ(GetU32(One().data + 4), static_cast<uint32_t>(CanAbortCode::kBadBlockSize));
}

}  // namespace
}  // namespace ankletune::controllers
