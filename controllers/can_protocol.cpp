// Frame layouts of the parameter-download protocol (see can_protocol.h and
// docs/can-protocol.md).
#include "controllers/can_protocol.h"

#include "controllers/parameter_block.h"

namespace ankletune::controllers {

uint32_t CanImageId(const uint8_t* image, uint32_t size) {
  return size < 4 ? 0 : Crc32(image, size - 4);
}

bool CanImageSealed(const uint8_t* image, uint32_t size) {
  return size >= 4 && GetU32(image + size - 4) == CanImageId(image, size);
}

const char* CanAbortReason(uint32_t code) {
  if (code >= static_cast<uint32_t>(CanAbortCode::kValidationBase) &&
      code < static_cast<uint32_t>(CanAbortCode::kValidationBase) + 0x100) {
    return "parameter block rejected by the device validator";
  }
  switch (static_cast<CanAbortCode>(code)) {
    case CanAbortCode::kNone: return "no error";
    case CanAbortCode::kTimeout: return "transfer timed out, half-received image discarded";
    case CanAbortCode::kBadCommand: return "unknown command specifier";
    case CanAbortCode::kBadBlockSize: return "unsupported segment size";
    case CanAbortCode::kBadSequence: return "end of transfer before all bytes arrived";
    case CanAbortCode::kCrcMismatch: return "image CRC-32 mismatch (seal, envelope or END)";
    case CanAbortCode::kTooLarge: return "image larger than the device slot";
    case CanAbortCode::kProtocolVersion: return "protocol version not supported";
    case CanAbortCode::kNoTransfer: return "no transfer in progress";
    case CanAbortCode::kSchemaMismatch: return "parameter schema does not match the firmware";
    case CanAbortCode::kFirmwareIncompatible:
      return "firmware version outside the set's compatibility range";
    case CanAbortCode::kLengthMismatch: return "envelope length does not match the transfer";
    case CanAbortCode::kBadEnvelope: return "bad envelope (magic or header CRC)";
    case CanAbortCode::kNothingStaged: return "no staged image with that CRC to commit";
    case CanAbortCode::kNoPrevious: return "no previous set with that CRC to roll back to";
    case CanAbortCode::kStorageFailed: return "device flash failed to erase or program the slot";
    case CanAbortCode::kHostAbort: return "cancelled by the host";
    case CanAbortCode::kValidationBase: break;
  }
  return "unknown abort code";
}

void EncodeEnvelope(const CanEnvelope& e, uint8_t out[kCanEnvelopeBytes]) {
  PutU32(out + 0, kCanEnvelopeMagic);
  PutU16(out + 4, e.schema_id);
  PutU16(out + 6, kCanEnvelopeBytes);
  PutU32(out + 8, e.firmware_min);
  PutU32(out + 12, e.firmware_max);
  PutU32(out + 16, e.generation);
  PutU32(out + 20, e.image_length);
  PutU32(out + 24, e.image_crc32);
  PutU32(out + 28, Crc32(out, 28));
}

CanAbortCode DecodeEnvelope(const uint8_t in[kCanEnvelopeBytes], CanEnvelope* e) {
  if (GetU32(in) != kCanEnvelopeMagic || GetU16(in + 6) != kCanEnvelopeBytes ||
      GetU32(in + 28) != Crc32(in, 28)) {
    return CanAbortCode::kBadEnvelope;
  }
  e->schema_id = GetU16(in + 4);
  e->firmware_min = GetU32(in + 8);
  e->firmware_max = GetU32(in + 12);
  e->generation = GetU32(in + 16);
  e->image_length = GetU32(in + 20);
  e->image_crc32 = GetU32(in + 24);
  return CanAbortCode::kNone;
}

CanFrame MakeCanMessage(uint32_t id, bool fd, CanCommand cs, uint8_t b1, uint8_t b2,
                        uint8_t b3, uint32_t value) {
  CanFrame f{};
  f.id = id;
  f.len = 8;
  f.flags = fd ? kCanFlagFd : 0;
  f.data[0] = static_cast<uint8_t>(cs);
  f.data[1] = b1;
  f.data[2] = b2;
  f.data[3] = b3;
  PutU32(f.data + 4, value);
  return f;
}

CanFrame MakeInitiate(uint8_t node, bool fd, uint8_t token, uint32_t stream_length) {
  return MakeCanMessage(kCanCommandIdBase + node, fd, CanCommand::kInitiate,
                        kCanProtocolVersion, fd ? kCanFdSegmentBytes : kCanClassicSegmentBytes,
                        token, stream_length);
}

CanFrame MakeInitiateAck(uint8_t node, bool fd, uint8_t token, uint8_t block_size,
                         uint32_t capacity) {
  return MakeCanMessage(kCanResponseIdBase + node, fd, CanCommand::kInitiateAck,
                        kCanProtocolVersion, block_size, token, capacity);
}

CanFrame MakeSegment(uint8_t node, bool fd, uint32_t index, bool last, const uint8_t* bytes,
                     uint8_t count) {
  CanFrame f{};
  f.id = kCanSegmentIdBase + node;
  f.flags = fd ? kCanFlagFd : 0;
  f.data[0] = static_cast<uint8_t>(CanSegmentSeq(index) | (last ? kCanSeqLastFlag : 0));
  for (uint8_t i = 0; i < count; ++i) f.data[1 + i] = bytes[i];
  // Full-size segments always; a short last segment is padded with zeros to a
  // valid length (the receiver knows the stream length from INITIATE).
  const uint8_t used = static_cast<uint8_t>(1 + count);
  f.len = fd ? CanFdRoundUpLength(used) : used;
  return f;
}

CanFrame MakeBlockEnd(uint8_t node, bool fd, uint8_t token, uint16_t segments, uint32_t crc) {
  return MakeCanMessage(kCanCommandIdBase + node, fd, CanCommand::kBlockEnd, token,
                        static_cast<uint8_t>(segments), static_cast<uint8_t>(segments >> 8),
                        crc);
}

CanFrame MakeBlockAck(uint8_t node, bool fd, uint8_t token, uint16_t segments, uint32_t crc) {
  return MakeCanMessage(kCanResponseIdBase + node, fd, CanCommand::kBlockAck, token,
                        static_cast<uint8_t>(segments), static_cast<uint8_t>(segments >> 8),
                        crc);
}

CanFrame MakeEnd(uint8_t node, bool fd, uint8_t token, uint32_t image_crc32) {
  return MakeCanMessage(kCanCommandIdBase + node, fd, CanCommand::kEnd, token, 0, 0,
                        image_crc32);
}

CanFrame MakeEndAck(uint8_t node, bool fd, uint8_t slot, uint32_t image_crc32) {
  return MakeCanMessage(kCanResponseIdBase + node, fd, CanCommand::kEndAck, slot, 0, 0,
                        image_crc32);
}

CanFrame MakeCommit(uint8_t node, bool fd, uint32_t image_crc32) {
  return MakeCanMessage(kCanCommandIdBase + node, fd, CanCommand::kCommit, 0, 0, 0,
                        image_crc32);
}

CanFrame MakeRollback(uint8_t node, bool fd, uint32_t image_crc32) {
  return MakeCanMessage(kCanCommandIdBase + node, fd, CanCommand::kRollback, 0, 0, 0,
                        image_crc32);
}

CanFrame MakeCommitAck(uint8_t node, bool fd, uint8_t status, uint8_t slot,
                       uint32_t image_crc32) {
  return MakeCanMessage(kCanResponseIdBase + node, fd, CanCommand::kCommitAck, status, slot, 0,
                        image_crc32);
}

CanFrame MakeRead(uint8_t node, bool fd, CanReadSelector selector) {
  return MakeCanMessage(kCanCommandIdBase + node, fd, CanCommand::kRead,
                        static_cast<uint8_t>(selector), 0, 0, 0);
}

CanFrame MakeReadAck(uint8_t node, bool fd, CanReadSelector selector, uint8_t flags,
                     uint8_t active_slot, uint32_t value) {
  return MakeCanMessage(kCanResponseIdBase + node, fd, CanCommand::kReadAck,
                        static_cast<uint8_t>(selector), flags, active_slot, value);
}

CanFrame MakeAbort(uint32_t id, bool fd, uint32_t code, uint8_t request_cs,
                   uint8_t request_token) {
  return MakeCanMessage(id, fd, CanCommand::kAbort, request_cs, request_token, 0, code);
}

}  // namespace ankletune::controllers
