// NOR flash as a device's non-volatile storage offers it, for the CAN
// receiver's two image slots (can_receiver.h): reads are memory-mapped,
// Erase() sets a whole sector to 0xFF, Program() can only clear bits (1 -> 0):
// programming a byte stores old & new, so a bit that must go 0 -> 1 needs
// the sector erased first. Program() reports such a write (and a write
// outside the region) as false, the way a driver that verifies after
// programming does.
//
// MemoryNorFlash keeps these rules over a memory region: the firmware's
// region is a linker section in the flash of the mps2-an500 memory map
// (firmware/mps2_an500.ld, `.nv_slots`; QEMU lets the core store to it, where
// a real MCU would go through its flash controller), host tools and tests
// pass an array.
//
// Example:
//   alignas(4) static uint8_t region[2 * kCanSlotCapacityBytes];
//   MemoryNorFlash flash(region, sizeof region, kNorFlashSectorBytes);
//   flash.Erase(0);                      // sector 0 now reads 0xFF
//   flash.Program(0, bytes, n);          // true: only 1 -> 0 transitions
//   flash.Program(0, bytes2, n);         // false if bytes2 sets a cleared bit
#ifndef ANKLETUNE_CONTROLLERS_NOR_FLASH_H_
#define ANKLETUNE_CONTROLLERS_NOR_FLASH_H_

#include <cstdint>

namespace ankletune::controllers {

// Erase granularity of the emulated part (a common serial/parallel NOR
// sector size).
inline constexpr uint32_t kNorFlashSectorBytes = 4096;

class NorFlash {
 public:
  virtual uint32_t size_bytes() const = 0;
  virtual uint32_t sector_bytes() const = 0;
  // The contents, memory-mapped (valid for size_bytes()).
  virtual const uint8_t* data() const = 0;
  // Erases the sector holding `offset` to 0xFF. False outside the region.
  virtual bool Erase(uint32_t offset) = 0;
  // Stores old & bytes[i] at offset + i. False if the region ends first or
  // any byte did not read back as written (a bit needed 0 -> 1).
  virtual bool Program(uint32_t offset, const uint8_t* bytes, uint32_t count) = 0;

 protected:
  ~NorFlash() = default;
};

class MemoryNorFlash final : public NorFlash {
 public:
  // size_bytes must be a multiple of sector_bytes (else the flash is empty:
  // size_bytes() == 0 and every erase/program fails).
  MemoryNorFlash(uint8_t* region, uint32_t size_bytes, uint32_t sector_bytes);

  uint32_t size_bytes() const override { return size_; }
  uint32_t sector_bytes() const override { return sector_; }
  const uint8_t* data() const override { return region_; }
  bool Erase(uint32_t offset) override;
  bool Program(uint32_t offset, const uint8_t* bytes, uint32_t count) override;

 private:
  uint8_t* region_;
  uint32_t size_;
  uint32_t sector_;
};

}  // namespace ankletune::controllers

#endif  // ANKLETUNE_CONTROLLERS_NOR_FLASH_H_
