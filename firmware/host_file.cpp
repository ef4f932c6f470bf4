// Host files over semihosting (see host_file.h).
#include "firmware/host_file.h"

#include "firmware/semihosting.h"

namespace ankletune::firmware {

HostFile::HostFile(const char* path, bool write) : handle_(HostOpen(path, write)) {}

HostFile::~HostFile() {
  if (handle_ >= 0) HostClose(handle_);
}

bool HostFile::ReadExact(void* buffer, uint32_t size) {
  auto* p = static_cast<uint8_t*>(buffer);
  while (size > 0) {
    const uint32_t n = HostRead(handle_, p, size);
    if (n == 0) return false;
    p += n;
    size -= n;
  }
  return true;
}

bool HostFile::WriteAll(const void* buffer, uint32_t size) {
  return HostWrite(handle_, buffer, size);
}

bool HostFile::Seek(uint32_t position) { return HostSeek(handle_, position); }

}  // namespace ankletune::firmware
