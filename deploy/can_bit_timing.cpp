// Exact CAN / CAN FD frame bit counts (see can_bit_timing.h).
#include "deploy/can_bit_timing.h"

#include <cstddef>
#include <vector>

namespace ankletune::deploy {
namespace {

void PutBits(std::vector<uint8_t>* bits, uint32_t value, int count) {
  for (int i = count - 1; i >= 0; --i) bits->push_back(static_cast<uint8_t>((value >> i) & 1u));
}

// Dynamic stuffing; returns the stuff bits inserted among the first
// `data_phase_from` source bits (nominal) and after (data phase).
void Stuff(const std::vector<uint8_t>& bits, std::size_t data_phase_from, int* nominal_stuff,
           int* data_stuff) {
  int run = 0;
  uint8_t last = 2;
  for (std::size_t i = 0; i < bits.size(); ++i) {
    if (bits[i] == last) {
      ++run;
    } else {
      last = bits[i];
      run = 1;
    }
    if (run == 5) {
      // The stuff bit belongs to the phase of the bit it follows.
      if (i < data_phase_from) {
        ++*nominal_stuff;
      } else {
        ++*data_stuff;
      }
      last = static_cast<uint8_t>(1 - last);
      run = 1;
    }
  }
}

constexpr int kTrailerBits = 1 + 2 + 7 + 3;  // CRC delim, ACK, EOF, IFS

}  // namespace

uint16_t CanCrc15(const uint8_t* bits, int count) {
  uint16_t crc = 0;
  for (int i = 0; i < count; ++i) {
    const bool next = ((bits[i] & 1u) ^ ((crc >> 14) & 1u)) != 0;
    crc = static_cast<uint16_t>((crc << 1) & 0x7FFF);
    if (next) crc ^= 0x4599;
  }
  return crc;
}

CanFrameBits CountFrameBits(const controllers::CanFrame& frame) {
  using namespace controllers;
  CanFrameBits out;
  if ((frame.flags & kCanFlagError) != 0) return out;
  const bool fd = (frame.flags & kCanFlagFd) != 0;
  const bool extended = (frame.flags & kCanFlagExtended) != 0;
  const bool remote = !fd && (frame.flags & kCanFlagRemote) != 0;
  const uint8_t len = fd ? CanFdRoundUpLength(frame.len)
                         : static_cast<uint8_t>(frame.len > 8 ? 8 : frame.len);
  std::vector<uint8_t> bits;
  bits.reserve(40 + 8 * len);
  bits.push_back(0);  // SOF
  if (extended) {
    PutBits(&bits, (frame.id >> 18) & 0x7FF, 11);
    bits.push_back(1);  // SRR
    bits.push_back(1);  // IDE
    PutBits(&bits, frame.id & 0x3FFFF, 18);
  } else {
    PutBits(&bits, frame.id & 0x7FF, 11);
  }
  std::size_t data_phase_from = ~std::size_t{0};
  if (fd) {
    bits.push_back(0);  // RRS
    if (!extended) bits.push_back(0);  // IDE
    bits.push_back(1);  // FDF
    bits.push_back(0);  // res
    const bool brs = (frame.flags & kCanFlagBrs) != 0;
    bits.push_back(brs ? 1 : 0);
    if (brs) data_phase_from = bits.size();
    bits.push_back((frame.flags & kCanFlagEsi) != 0 ? 1 : 0);
  } else {
    bits.push_back(remote ? 1 : 0);  // RTR
    if (extended) {
      bits.push_back(0);  // r1
    } else {
      bits.push_back(0);  // IDE
    }
    bits.push_back(0);  // r0
  }
  PutBits(&bits, CanLengthToDlc(len), 4);
  if (!remote) {
    for (uint8_t i = 0; i < len; ++i) PutBits(&bits, frame.data[i], 8);
  }
  int nominal_stuff = 0;
  int data_stuff = 0;
  if (!fd) {
    PutBits(&bits, CanCrc15(bits.data(), static_cast<int>(bits.size())), 15);
    Stuff(bits, data_phase_from, &nominal_stuff, &data_stuff);
    out.nominal_bits = static_cast<int>(bits.size()) + nominal_stuff + kTrailerBits;
    out.stuff_bits = nominal_stuff;
    return out;
  }
  Stuff(bits, data_phase_from, &nominal_stuff, &data_stuff);
  const int crc_bits = len <= 16 ? 17 : 21;
  const int fixed_stuff = 1 + (4 + crc_bits) / 4;
  const int tail = 4 + crc_bits + fixed_stuff;  // stuff count + CRC, fixed-stuffed
  out.stuff_bits = nominal_stuff + data_stuff + fixed_stuff;
  if (data_phase_from == ~std::size_t{0}) {
    out.nominal_bits = static_cast<int>(bits.size()) + nominal_stuff + tail + kTrailerBits;
  } else {
    out.nominal_bits = static_cast<int>(data_phase_from) + nominal_stuff + kTrailerBits;
    out.data_bits = static_cast<int>(bits.size() - data_phase_from) + data_stuff + tail;
  }
  return out;
}

int64_t FrameDurationNs(const controllers::CanFrame& frame, const CanBitTiming& timing) {
  const CanFrameBits b = CountFrameBits(frame);
  const int64_t data_rate = timing.data_bit_rate > 0 ? timing.data_bit_rate : timing.nominal_bit_rate;
  return (static_cast<int64_t>(b.nominal_bits) * 1'000'000'000 + timing.nominal_bit_rate - 1) /
             timing.nominal_bit_rate +
         (static_cast<int64_t>(b.data_bits) * 1'000'000'000 + data_rate - 1) / data_rate;
}

}  // namespace ankletune::deploy
