// The parameter-download protocol over CAN / CAN FD: identifiers, command
// specifiers, abort codes, the image envelope and the byte layout of every
// frame (docs/can-protocol.md has the tables). Shared by the device receiver
// (controllers/can_receiver.h) and the host sender (deploy/can_push.h), so
// the layout exists exactly once.
//
// Modelled on CANopen SDO block download (CiA 301 §7.2.4.3.11): the host
// initiates, the device answers with a block size, the host streams up to
// that many numbered segments, the device acknowledges each block with the
// last in-order sequence number (the host resends from there), an end frame
// carries the CRC, and either side may abort with a 32-bit code. Unlike SDO
// the stored image only becomes active by a separate COMMIT that the device
// honours at a safe instant, and two slots allow a rollback; and each block
// is closed by a BLOCK_END carrying the running CRC-32 of the stream, so a
// corrupted segment costs one block (the device rewinds to the last
// verified block), not the whole transfer.
//
// Protocol version changelog (kCanProtocolVersion):
//   1  first version: INITIATE, segments, BLOCK_END/BLOCK_ACK with a running
//      CRC-32 per block, END, COMMIT, ROLLBACK, READ, ABORT; 32-byte
//      envelope; sequence numbers 1..127 continuing across blocks.
#ifndef ANKLETUNE_CONTROLLERS_CAN_PROTOCOL_H_
#define ANKLETUNE_CONTROLLERS_CAN_PROTOCOL_H_

#include <cstddef>
#include <cstdint>

#include "controllers/can_frame.h"

namespace ankletune::controllers {

inline constexpr uint8_t kCanProtocolVersion = 1;

// Identifiers (11-bit), CANopen-style: function base + node id (1..127).
inline constexpr uint32_t kCanCommandIdBase = 0x600;   // host -> device commands
inline constexpr uint32_t kCanResponseIdBase = 0x580;  // device -> host responses
inline constexpr uint32_t kCanSegmentIdBase = 0x680;   // host -> device data segments
inline constexpr uint8_t kCanMinNode = 1;
inline constexpr uint8_t kCanMaxNode = 127;

// Byte 0 of command and response frames.
enum class CanCommand : uint8_t {
  kInitiate = 0x10,
  kEnd = 0x11,
  kBlockEnd = 0x12,
  kCommit = 0x14,
  kRead = 0x15,
  kRollback = 0x16,
  kAbort = 0x80,  // both directions
  kInitiateAck = 0x90,
  kEndAck = 0x91,
  kCommitAck = 0x94,
  kReadAck = 0x95,
  kBlockAck = 0xA0,
};

// READ selectors (byte 1 of READ / READ_ACK).
enum class CanReadSelector : uint8_t {
  kActiveCrc = 0,
  kActiveGeneration = 1,
  kPreviousCrc = 2,
  kPreviousGeneration = 3,
  kFirmwareVersion = 4,
};

// READ_ACK byte 2 flag bits.
inline constexpr uint8_t kCanReadFlagCommitPending = 0x01;
inline constexpr uint8_t kCanReadFlagPreviousValid = 0x02;
inline constexpr uint8_t kCanReadFlagStaged = 0x04;
inline constexpr uint8_t kCanReadFlagReceiving = 0x08;

// COMMIT_ACK byte 1.
inline constexpr uint8_t kCanCommitApplied = 0;
inline constexpr uint8_t kCanCommitPending = 1;

// Abort codes (bytes 4..7 of ABORT). Never renumber: logs and host tools
// interpret them. The 0x0504xxxx / 0x0604xxxx / 0x0607xxxx ranges follow
// CiA 301's SDO abort classes; 0x08000100 + f carries ParameterFault f.
enum class CanAbortCode : uint32_t {
  kNone = 0,
  kTimeout = 0x05040000,            // device: transfer stalled, image discarded
  kBadCommand = 0x05040001,         // unknown command specifier
  kBadBlockSize = 0x05040002,       // segment size not 7 (classic) / 63 (FD)
  kBadSequence = 0x05040003,        // END before all bytes arrived and verified
  kCrcMismatch = 0x05040004,        // image seal broken or id differs from envelope/END
  kTooLarge = 0x05040005,           // image larger than a slot
  kProtocolVersion = 0x05040006,    // host speaks another protocol version
  kNoTransfer = 0x05040007,         // BLOCK_END/END with no transfer in progress
  kStorageFailed = 0x06060000,      // device: slot flash failed to erase or program
  kSchemaMismatch = 0x06040043,     // envelope schema id != device schema
  kFirmwareIncompatible = 0x06040047,  // device firmware outside [min, max]
  kLengthMismatch = 0x06070010,     // envelope length != INITIATE length
  kBadEnvelope = 0x08000020,        // wrong magic or header CRC
  kNothingStaged = 0x08000022,      // COMMIT without a matching staged image
  kNoPrevious = 0x08000023,         // ROLLBACK without a matching previous set
  kHostAbort = 0x08000024,          // host cancelled
  kValidationBase = 0x08000100,     // + ParameterFault: device validator refused
};

// Images end with their own seal: a little-endian CRC-32 of every byte
// before it (the ParameterBlock's crc32 field). The protocol names an image
// by that seal ("image id": END, COMMIT, ROLLBACK, READ and the envelope
// carry it). Not the CRC-32 of the whole image: over data followed by its
// own CRC-32 that is the same constant (0x2144DF1C) for every sealed image.
uint32_t CanImageId(const uint8_t* image, uint32_t size);  // Crc32 of bytes [0, size - 4)
bool CanImageSealed(const uint8_t* image, uint32_t size);  // size >= 4, trailing u32 == id

// Human-readable reason for an abort code (static string, never null).
const char* CanAbortReason(uint32_t code);

// The envelope: the first kCanEnvelopeBytes of every transferred stream,
// followed by the image. Little-endian on the wire.
//   0  magic 'A','T','P','S'     16  generation
//   4  schema id (u16)           20  image length (bytes)
//   6  envelope bytes (u16 = 32) 24  image CRC-32
//   8  firmware min (u32)        28  CRC-32 of bytes 0..27
//  12  firmware max (u32)           (24: image id, see CanImageId)
inline constexpr uint32_t kCanEnvelopeMagic = 0x53505441;  // "ATPS" little-endian
inline constexpr uint16_t kCanEnvelopeBytes = 32;

struct CanEnvelope {
  uint16_t schema_id;
  uint32_t firmware_min;
  uint32_t firmware_max;
  uint32_t generation;
  uint32_t image_length;
  uint32_t image_crc32;  // image id (CanImageId)
};

// Writes the 32 envelope bytes (computes the header CRC).
void EncodeEnvelope(const CanEnvelope& envelope, uint8_t out[kCanEnvelopeBytes]);
// Parses and checks magic, envelope size and header CRC; returns kNone or
// kBadEnvelope.
CanAbortCode DecodeEnvelope(const uint8_t in[kCanEnvelopeBytes], CanEnvelope* envelope);

// Data bytes per segment: frame payload minus the sequence byte.
inline constexpr uint8_t kCanClassicSegmentBytes = 7;
inline constexpr uint8_t kCanFdSegmentBytes = 63;
inline constexpr uint8_t kCanSeqLastFlag = 0x80;
inline constexpr uint8_t kCanMaxSeq = 127;
// Largest stream (envelope + image) the 16-bit segment count can address.
inline constexpr uint32_t kCanMaxSegments = 65535;

// Sequence number (1..127) of zero-based segment index i; numbers continue
// across blocks so a late duplicate carries the number of the same bytes.
inline uint8_t CanSegmentSeq(uint32_t index) {
  return static_cast<uint8_t>(index % kCanMaxSeq + 1);
}

// Little-endian helpers.
inline void PutU16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v);
  p[1] = static_cast<uint8_t>(v >> 8);
}
inline void PutU32(uint8_t* p, uint32_t v) {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<uint8_t>(v >> (8 * i));
}
inline uint16_t GetU16(const uint8_t* p) {
  return static_cast<uint16_t>(p[0] | (p[1] << 8));
}
inline uint32_t GetU32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
         (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
}

// Frame builders (every command/response is 8 bytes; `fd` marks it an FD
// frame so an FD-only bus carries it).
//   command(cs, b1, b2, b3, u32)  -> [cs b1 b2 b3 u32le]
CanFrame MakeCanMessage(uint32_t id, bool fd, CanCommand cs, uint8_t b1, uint8_t b2,
                        uint8_t b3, uint32_t value);
CanFrame MakeInitiate(uint8_t node, bool fd, uint8_t token, uint32_t stream_length);
CanFrame MakeInitiateAck(uint8_t node, bool fd, uint8_t token, uint8_t block_size,
                         uint32_t capacity);
// Segment with zero-based index `index`, `count` data bytes (<= segment size).
CanFrame MakeSegment(uint8_t node, bool fd, uint32_t index, bool last, const uint8_t* bytes,
                     uint8_t count);
// BLOCK_END / BLOCK_ACK: `segments` = segment count reached, `crc` = running
// CRC-32 (Crc32Update from 0) of the stream bytes those segments carry.
CanFrame MakeBlockEnd(uint8_t node, bool fd, uint8_t token, uint16_t segments, uint32_t crc);
CanFrame MakeBlockAck(uint8_t node, bool fd, uint8_t token, uint16_t segments, uint32_t crc);
CanFrame MakeEnd(uint8_t node, bool fd, uint8_t token, uint32_t image_crc32);
CanFrame MakeEndAck(uint8_t node, bool fd, uint8_t slot, uint32_t image_crc32);
CanFrame MakeCommit(uint8_t node, bool fd, uint32_t image_crc32);
CanFrame MakeRollback(uint8_t node, bool fd, uint32_t image_crc32);
CanFrame MakeCommitAck(uint8_t node, bool fd, uint8_t status, uint8_t slot,
                       uint32_t image_crc32);
CanFrame MakeRead(uint8_t node, bool fd, CanReadSelector selector);
CanFrame MakeReadAck(uint8_t node, bool fd, CanReadSelector selector, uint8_t flags,
                     uint8_t active_slot, uint32_t value);
// ABORT: [1] command specifier and [2] token of the request it answers (0
// when unsolicited, e.g. a device timeout carries only the token), so a late
// or garbled abort is never taken for the answer to another request.
CanFrame MakeAbort(uint32_t id, bool fd, uint32_t code, uint8_t request_cs = 0,
                   uint8_t request_token = 0);

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_CAN_PROTOCOL_H_
