// NOR flash rules of MemoryNorFlash against what the cells do: erase to
// 0xFF per sector, programming only clears bits (stores old & new).
#include "controllers/nor_flash.h"

#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

namespace ankletune::controllers {
namespace {

TEST(MemoryNorFlash, EraseSetsOneWholeSectorToOnes) {
  std::vector<uint8_t> region(3 * 64, 0x00);
  MemoryNorFlash flash(region.data(), 3 * 64, 64);
  ASSERT_EQ(flash.size_bytes(), 192u);
  EXPECT_TRUE(flash.Erase(64 + 17));  // any offset inside sector 1
  for (int i = 0; i < 192; ++i) EXPECT_EQ(region[i], (i >= 64 && i < 128) ? 0xFF : 0x00) << i;
  EXPECT_FALSE(flash.Erase(192));
}

TEST(MemoryNorFlash, ProgramOnlyClearsBits) {
  std::vector<uint8_t> region(64, 0xFF);
  MemoryNorFlash flash(region.data(), 64, 64);
  const uint8_t first[2] = {0xA5, 0x0F};
  EXPECT_TRUE(flash.Program(10, first, 2));
  EXPECT_EQ(region[10], 0xA5);
  EXPECT_EQ(region[11], 0x0F);
  // Clearing more bits of programmed bytes works without an erase ...
  const uint8_t fewer[2] = {0x21, 0x0E};
  EXPECT_TRUE(flash.Program(10, fewer, 2));
  EXPECT_EQ(region[10], 0x21);
  // ... setting one back to 1 does not: the cell keeps old & new.
  const uint8_t more[1] = {0x23};
  EXPECT_FALSE(flash.Program(10, more, 1));
  EXPECT_EQ(region[10], 0x21 & 0x23);
  EXPECT_TRUE(flash.Erase(0));
  EXPECT_TRUE(flash.Program(10, more, 1));
  EXPECT_EQ(region[10], 0x23);
}

TEST(MemoryNorFlash, WritesOutsideTheRegionAndBadGeometryFail) {
  std::vector<uint8_t> region(128, 0xFF);
  MemoryNorFlash flash(region.data(), 128, 64);
  const uint8_t b[4] = {0, 0, 0, 0};
  EXPECT_FALSE(flash.Program(126, b, 4));
  EXPECT_EQ(region[126], 0xFF);  // nothing written
  EXPECT_TRUE(flash.Program(124, b, 4));
  MemoryNorFlash odd(region.data(), 100, 64);  // not whole sectors
  EXPECT_EQ(odd.size_bytes(), 0u);
  EXPECT_FALSE(odd.Erase(0));
  EXPECT_FALSE(odd.Program(0, b, 1));
}

}  // namespace
}  // namespace ankletune::controllers
