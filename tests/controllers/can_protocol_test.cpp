// Golden bytes of every frame of the parameter-download protocol, written
// out by hand from the tables in docs/can-protocol.md (little-endian fields).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstring>
#include <string>

#include "controllers/can_protocol.h"
#include "controllers/parameter_block.h"

namespace ankletune::controllers {
namespace {

std::string Hex(const CanFrame& f) {
  std::string s;
  char buf[4];
  for (int i = 0; i < f.len; ++i) {
    std::snprintf(buf, sizeof buf, "%02x", f.data[i]);
    s += buf;
  }
  return s;
}

constexpr uint8_t kNode = 5;
constexpr uint8_t kToken = 0x2A;
constexpr uint32_t kCrc = 0xCBF43926;  // CRC-32 of "123456789"

TEST(CanProtocol, VersionAndIdentifiers) {
  EXPECT_EQ(kCanProtocolVersion, 1);
  EXPECT_EQ(MakeInitiate(kNode, false, kToken, 0).id, 0x605u);
  EXPECT_EQ(MakeInitiateAck(kNode, false, kToken, 127, 0).id, 0x585u);
  const uint8_t b = 0;
  EXPECT_EQ(MakeSegment(kNode, false, 0, false, &b, 1).id, 0x685u);
}

TEST(CanProtocol, CommandFrames) {
  // INITIATE: cs, version, segment bytes, token, stream length 12684 = 0x318C.
  EXPECT_EQ(Hex(MakeInitiate(kNode, false, kToken, 12684)), "1001072a8c310000");
  EXPECT_EQ(Hex(MakeInitiate(kNode, true, kToken, 12684)), "10013f2a8c310000");
  EXPECT_EQ(MakeInitiate(kNode, true, kToken, 12684).flags, kCanFlagFd);
  // BLOCK_END: cs, token, segment count 0x0102 (LE), running CRC.
  EXPECT_EQ(Hex(MakeBlockEnd(kNode, false, kToken, 0x0102, 0xDEADBEEF)), "122a0201efbeadde");
  EXPECT_EQ(Hex(MakeEnd(kNode, false, kToken, kCrc)), "112a00002639f4cb");
  EXPECT_EQ(Hex(MakeCommit(kNode, false, kCrc)), "140000002639f4cb");
  EXPECT_EQ(Hex(MakeRollback(kNode, false, kCrc)), "160000002639f4cb");
  EXPECT_EQ(Hex(MakeRead(kNode, false, CanReadSelector::kActiveGeneration)), "1501000000000000");
  EXPECT_EQ(Hex(MakeAbort(0x605, false, static_cast<uint32_t>(CanAbortCode::kHostAbort))),
            "8000000024000008");
}

TEST(CanProtocol, ResponseFrames) {
  // INITIATE_ACK: cs, version, block size 127, token, capacity 16416 = 0x4020.
  EXPECT_EQ(Hex(MakeInitiateAck(kNode, false, kToken, 127, 16416)), "90017f2a20400000");
  EXPECT_EQ(Hex(MakeBlockAck(kNode, false, kToken, 0x0102, 0xDEADBEEF)), "a02a0201efbeadde");
  EXPECT_EQ(Hex(MakeEndAck(kNode, false, 1, kCrc)), "910100002639f4cb");
  EXPECT_EQ(Hex(MakeCommitAck(kNode, false, kCanCommitPending, 1, kCrc)), "940101002639f4cb");
  EXPECT_EQ(Hex(MakeReadAck(kNode, false, CanReadSelector::kActiveGeneration,
                            kCanReadFlagCommitPending | kCanReadFlagPreviousValid, 1, 7)),
            "9501030107000000");
  // ABORT echoes the request (INITIATE, token) it answers: schema mismatch.
  EXPECT_EQ(Hex(MakeAbort(0x585, false, static_cast<uint32_t>(CanAbortCode::kSchemaMismatch),
                          0x10, kToken)),
            "80102a0043000406");
}

TEST(CanProtocol, SegmentFrames) {
  const uint8_t bytes[63] = {0x41, 0x54, 0x50, 0x53, 0x01, 0x00, 0x20};
  EXPECT_EQ(Hex(MakeSegment(kNode, false, 0, false, bytes, 7)), "01415450530100" "20");
  // Sequence numbers run 1..127 and continue across blocks.
  EXPECT_EQ(MakeSegment(kNode, false, 126, false, bytes, 7).data[0], 0x7f);
  EXPECT_EQ(MakeSegment(kNode, false, 127, false, bytes, 7).data[0], 0x01);
  // The last segment carries 0x80; a short classic segment is a short frame.
  EXPECT_EQ(Hex(MakeSegment(kNode, false, 3, true, bytes, 2)), "844154");
  // CAN FD: 63 data bytes in a 64-byte frame; a short last one is padded to
  // the next FD length (1 + 10 = 11 -> 12).
  const CanFrame full = MakeSegment(kNode, true, 0, false, bytes, 63);
  EXPECT_EQ(full.len, 64);
  EXPECT_EQ(full.flags, kCanFlagFd);
  const CanFrame tail = MakeSegment(kNode, true, 1, true, bytes, 10);
  EXPECT_EQ(tail.len, 12);
  EXPECT_EQ(Hex(tail), "824154505301002000000000");
}

TEST(CanProtocol, EnvelopeBytes) {
  ASSERT_EQ(Crc32("123456789", 9), kCrc);  // the CRC-32/IEEE check value
  CanEnvelope e{1, 0x00010000, 0x0001FFFF, 7, 12652, kCrc};
  uint8_t out[kCanEnvelopeBytes];
  EncodeEnvelope(e, out);
  CanFrame view{};
  view.len = 28;
  std::memcpy(view.data, out, 28);
  EXPECT_EQ(Hex(view),
            "41545053" "0100" "2000" "00000100" "ffff0100" "07000000" "6c310000" "2639f4cb");
  EXPECT_EQ(GetU32(out + 28), Crc32(out, 28));
  CanEnvelope back{};
  ASSERT_EQ(DecodeEnvelope(out, &back), CanAbortCode::kNone);
  EXPECT_EQ(back.generation, 7u);
  EXPECT_EQ(back.image_length, 12652u);
  EXPECT_EQ(back.firmware_max, 0x0001FFFFu);
  out[17] ^= 0x01;  // generation corrupted: header CRC fails
  EXPECT_EQ(DecodeEnvelope(out, &back), CanAbortCode::kBadEnvelope);
}

TEST(CanProtocol, AbortReasons) {
  EXPECT_STREQ(CanAbortReason(static_cast<uint32_t>(CanAbortCode::kTimeout)),
               "transfer timed out, half-received image discarded");
  EXPECT_STREQ(CanAbortReason(0x08000100 + 8), "parameter block rejected by the device validator");
  EXPECT_STREQ(CanAbortReason(0x12345678), "unknown abort code");
}

}  // namespace
}  // namespace ankletune::controllers
