// Frame bit counts: a hand-worked frame, the classic worst-case bound, and a
// second implementation written here (bits as a '0'/'1' string, CRC-15 by
// long division with appended zeros, stuffing by scanning the string)
// compared over random frames.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include "controllers/can_frame.h"
#include "deploy/can_bit_timing.h"

namespace ankletune::deploy {
namespace {

namespace c = ankletune::controllers;

std::string Bits(uint32_t v, int n) {
  std::string s;
  for (int i = n - 1; i >= 0; --i) s += ((v >> i) & 1u) ? '1' : '0';
  return s;
}

// CRC-15/CAN as the remainder of (message * x^15) / (x^15 + 0x4599 terms).
std::string Crc15ByDivision(const std::string& message) {
  const std::string poly = "1" + Bits(0x4599, 15);
  std::string r = message + std::string(15, '0');
  for (size_t i = 0; i + 15 < r.size(); ++i) {
    if (r[i] != '1') continue;
    for (size_t k = 0; k < poly.size(); ++k) r[i + k] = r[i + k] == poly[k] ? '0' : '1';
  }
  return r.substr(r.size() - 15);
}

int StuffBits(const std::string& s) {
  int count = 0;
  std::string out;
  for (char b : s) {
    out += b;
    const size_t n = out.size();
    if (n >= 5 && out.compare(n - 5, 5, std::string(5, b)) == 0) {
      out += b == '0' ? '1' : '0';
      ++count;
    }
  }
  return count;
}

int ReferenceClassicStandardBits(const c::CanFrame& f) {
  std::string s = "0" + Bits(f.id, 11) + "0" + "0" + "0" + Bits(f.len, 4);
  for (int i = 0; i < f.len; ++i) s += Bits(f.data[i], 8);
  s += Crc15ByDivision(s);
  return static_cast<int>(s.size()) + StuffBits(s) + 13;
}

TEST(CanBitTiming, AllZeroFrameWorkedByHand) {
  // 34 zero bits (SOF, id 0x000, RTR, IDE, r0, DLC 0, CRC of zeros = 0),
  // a stuff bit after every 5 equal bits: 6, plus 13 trailing bits.
  c::CanFrame f{};
  const CanFrameBits b = CountFrameBits(f);
  EXPECT_EQ(b.stuff_bits, 6);
  EXPECT_EQ(b.total(), 53);
  EXPECT_EQ(FrameDurationNs(f, CanBitTiming{}), 53'000);  // 53 us at 1 Mbit/s
  EXPECT_EQ(FrameDurationNs(f, CanBitTiming{500'000, 0}), 106'000);
}

TEST(CanBitTiming, Crc15MatchesLongDivision) {
  std::mt19937 rng(3);
  for (int t = 0; t < 200; ++t) {
    const int n = 1 + static_cast<int>(rng() % 100);
    std::string s;
    std::vector<uint8_t> bits;
    for (int i = 0; i < n; ++i) {
      const uint8_t b = rng() & 1u;
      bits.push_back(b);
      s += b ? '1' : '0';
    }
    EXPECT_EQ(Bits(CanCrc15(bits.data(), n), 15), Crc15ByDivision(s));
  }
}

TEST(CanBitTiming, ClassicFramesMatchTheReferenceAndTheWorstCaseBound) {
  std::mt19937 rng(5);
  for (int t = 0; t < 2000; ++t) {
    c::CanFrame f{};
    f.id = rng() & 0x7FF;
    f.len = static_cast<uint8_t>(rng() % 9);
    for (int i = 0; i < f.len; ++i) f.data[i] = static_cast<uint8_t>(t % 3 == 0 ? 0 : rng());
    const int bits = CountFrameBits(f).total();
    ASSERT_EQ(bits, ReferenceClassicStandardBits(f)) << "frame " << t;
    // 34 + 8n stuffable bits get at most floor((34 + 8n - 1) / 4) stuff bits.
    const int stuffable = 34 + 8 * f.len;
    EXPECT_GE(bits, stuffable + 13);
    EXPECT_LE(bits, stuffable + 13 + (stuffable - 1) / 4);
  }
}

TEST(CanBitTiming, FdFramesCountFixedStuffBitsAndDataPhase) {
  c::CanFrame f{};
  f.id = 0x685;
  f.flags = c::kCanFlagFd;
  f.len = 64;
  for (int i = 0; i < 64; ++i) f.data[i] = 0x55;  // alternating: no dynamic stuffing in data
  const CanFrameBits b = CountFrameBits(f);
  // SOF..DLC: 1 + 11 + RRS, IDE, FDF, res, BRS, ESI + 4 = 22 bits, 512 data
  // bits; CRC-21 + 4-bit stuff count + 7 fixed stuff bits; 13 trailing.
  const int dynamic = b.stuff_bits - 7;
  EXPECT_EQ(b.total(), 22 + 512 + 4 + 21 + 7 + 13 + dynamic);
  EXPECT_EQ(b.data_bits, 0);
  // With BRS at 5 Mbit/s the data phase is 5x faster.
  f.flags |= c::kCanFlagBrs;
  const CanFrameBits brs = CountFrameBits(f);
  EXPECT_GT(brs.data_bits, 512);
  EXPECT_LT(FrameDurationNs(f, CanBitTiming{1'000'000, 5'000'000}),
            FrameDurationNs(f, CanBitTiming{1'000'000, 0}) / 3);
}

}  // namespace
}  // namespace ankletune::deploy
