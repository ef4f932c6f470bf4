// How long a frame occupies the bus: the exact bit count of a CAN 2.0 or
// CAN FD data frame including its stuff bits (ISO 11898-1:2015 §10).
//
// Classic frames (11- or 29-bit id): SOF, arbitration, control, data and the
// CRC-15 sequence are bit-stuffed dynamically (a complementary bit after
// every five equal bits; the stuff bit counts toward the next run); the CRC
// is computed over the real bits, so the count is exact, not a worst case.
// Then CRC delimiter, ACK slot + delimiter, 7-bit EOF and 3-bit intermission
// (13 bits) are counted without stuffing.
// CAN FD: SOF through the data field are stuffed dynamically; the stuff-count
// field (4 bits) and the CRC-17 (<= 16 data bytes) or CRC-21 follow with
// fixed stuff bits (one before the stuff count, one after every 4 bits), the
// same 13 trailing bits. With BRS, the bits from after the BRS bit to the
// CRC delimiter run at the data bit rate.
//
// Example: a classic 0x000 frame with no data is 34 zero bits before
// stuffing, 6 stuff bits, plus 13: 53 bits = 53 us at 1 Mbit/s.
#pragma once

#include <cstdint>

#include "controllers/can_frame.h"

namespace ankletune::deploy {

struct CanBitTiming {
  int64_t nominal_bit_rate = 1'000'000;  // bit/s (arbitration phase)
  int64_t data_bit_rate = 0;             // bit/s for FD+BRS data phase; 0 = nominal
};

struct CanFrameBits {
  int nominal_bits = 0;  // at the nominal rate, stuff bits included
  int data_bits = 0;     // at the data rate (FD with BRS only)
  int stuff_bits = 0;    // dynamic + fixed stuff bits (included above)
  int total() const { return nominal_bits + data_bits; }
};

// CRC-15/CAN (polynomial 0x4599, init 0) over `count` bits (one per byte).
uint16_t CanCrc15(const uint8_t* bits, int count);

CanFrameBits CountFrameBits(const controllers::CanFrame& frame);
int64_t FrameDurationNs(const controllers::CanFrame& frame, const CanBitTiming& timing);

}  // namespace ankletune::deploy
