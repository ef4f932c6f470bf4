// One CAN or CAN FD frame as both ends of the parameter protocol see it.
//
// The layout is deliberately plain (no heap, fixed 64-byte payload) so the
// device-side receiver (controllers/can_receiver.h) and the host tools
// (deploy/) share it. Classic CAN carries 0..8 data bytes; CAN FD carries
// one of the lengths 0..8, 12, 16, 20, 24, 32, 48, 64 (ISO 11898-1:2015,
// DLC table). Identifiers are 11-bit unless kCanFlagExtended is set.
#ifndef ANKLETUNE_CONTROLLERS_CAN_FRAME_H_
#define ANKLETUNE_CONTROLLERS_CAN_FRAME_H_

#include <cstdint>

namespace ankletune::controllers {

inline constexpr uint8_t kCanClassicMaxBytes = 8;
inline constexpr uint8_t kCanFdMaxBytes = 64;

// Frame flags (bit set in CanFrame::flags).
inline constexpr uint8_t kCanFlagFd = 0x01;        // CAN FD frame (FDF)
inline constexpr uint8_t kCanFlagBrs = 0x02;       // FD bit-rate switch
inline constexpr uint8_t kCanFlagEsi = 0x04;       // FD error-state indicator
inline constexpr uint8_t kCanFlagExtended = 0x08;  // 29-bit identifier
inline constexpr uint8_t kCanFlagRemote = 0x10;    // classic remote request
inline constexpr uint8_t kCanFlagError = 0x20;     // SocketCAN error frame

struct CanFrame {
  uint32_t id;    // 11 or 29 bits (error class bits for error frames)
  uint8_t len;    // payload bytes actually carried
  uint8_t flags;  // kCanFlag*
  uint8_t data[kCanFdMaxBytes];
};

// True when `len` is a length a frame of this kind can carry.
inline bool IsValidCanLength(uint8_t len, bool fd) {
  if (!fd) return len <= kCanClassicMaxBytes;
  if (len <= 8) return true;
  return len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 ||
         len == 64;
}

// Smallest CAN FD length >= n (n <= 64).
inline uint8_t CanFdRoundUpLength(uint8_t n) {
  if (n <= 8) return n;
  if (n <= 12) return 12;
  if (n <= 16) return 16;
  if (n <= 20) return 20;
  if (n <= 24) return 24;
  if (n <= 32) return 32;
  if (n <= 48) return 48;
  return 64;
}

// DLC code (0..15) for a valid length.
inline uint8_t CanLengthToDlc(uint8_t len) {
  if (len <= 8) return len;
  if (len <= 12) return 9;
  if (len <= 16) return 10;
  if (len <= 20) return 11;
  if (len <= 24) return 12;
  if (len <= 32) return 13;
  if (len <= 48) return 14;
  return 15;
}

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_CAN_FRAME_H_
