// A host file over semihosting with whole-record reads and writes, and the
// exit statuses the firmware programs report (tests/firmware reads them).
#ifndef ANKLETUNE_FIRMWARE_HOST_FILE_H_
#define ANKLETUNE_FIRMWARE_HOST_FILE_H_

#include <cstdint>

namespace ankletune::firmware {

// Exit statuses shared by the firmware programs.
enum ExitStatus : int {
  kExitOk = 0,
  kExitUsage = 2,        // wrong command line
  kExitOpenFailed = 3,   // a host file could not be opened
  kExitBadInput = 4,     // malformed input file (magic, version, counts)
  kExitShortRead = 5,    // input ended early
  kExitWriteFailed = 6,
  kExitCheckFailed = 7,  // the program's own check failed (it says which)
};

class HostFile {
 public:
  // Opens `path` for reading ("rb") or writing ("wb"); ok() says whether it did.
  HostFile(const char* path, bool write);
  ~HostFile();
  HostFile(const HostFile&) = delete;
  HostFile& operator=(const HostFile&) = delete;

  bool ok() const { return handle_ >= 0; }
  // Reads exactly size bytes; false at a short read.
  bool ReadExact(void* buffer, uint32_t size);
  bool WriteAll(const void* buffer, uint32_t size);
  bool Seek(uint32_t position);

 private:
  int32_t handle_;
};

}  // namespace ankletune::firmware

#endif  // ANKLETUNE_FIRMWARE_HOST_FILE_H_
