// NOR erase/program rules over a memory region (see nor_flash.h).
#include "controllers/nor_flash.h"

namespace ankletune::controllers {

MemoryNorFlash::MemoryNorFlash(uint8_t* region, uint32_t size_bytes, uint32_t sector_bytes)
    : region_(region), size_(0), sector_(sector_bytes) {
  if (region != nullptr && sector_bytes > 0 && size_bytes % sector_bytes == 0) size_ = size_bytes;
}

bool MemoryNorFlash::Erase(uint32_t offset) {
  if (offset >= size_) return false;
  const uint32_t start = offset - offset % sector_;
  for (uint32_t i = 0; i < sector_; ++i) region_[start + i] = 0xFF;
  return true;
}

bool MemoryNorFlash::Program(uint32_t offset, const uint8_t* bytes, uint32_t count) {
  if (offset > size_ || count > size_ - offset) return false;
  bool ok = true;
  for (uint32_t i = 0; i < count; ++i) {
    // What the cells do: a programmed 0 stays 0 until the sector is erased.
    const uint8_t stored = static_cast<uint8_t>(region_[offset + i] & bytes[i]);
    region_[offset + i] = stored;
    ok = ok && stored == bytes[i];
  }
  return ok;
}

}  // namespace ankletune::controllers
