// Semihosting calls (see semihosting.h).
#include "firmware/semihosting.h"

#include <cstring>

namespace ankletune::firmware {
namespace {

// Operation numbers of the semihosting specification.
constexpr uint32_t kSysOpen = 0x01;
constexpr uint32_t kSysClose = 0x02;
constexpr uint32_t kSysWrite0 = 0x04;
constexpr uint32_t kSysWrite = 0x05;
constexpr uint32_t kSysRead = 0x06;
constexpr uint32_t kSysSeek = 0x0A;
constexpr uint32_t kSysGetCmdline = 0x15;
constexpr uint32_t kSysExitExtended = 0x20;
// ADP_Stopped_ApplicationExit: with SYS_EXIT_EXTENDED the second word is
// the exit status the host returns.
constexpr uint32_t kAdpStoppedApplicationExit = 0x20026;
// SYS_OPEN modes (ISO C fopen order): 1 "rb", 5 "wb".
constexpr uint32_t kModeReadBinary = 1;
constexpr uint32_t kModeWriteBinary = 5;

uint32_t Call(uint32_t op, const void* args) {
  uint32_t result;
  asm volatile(
      "mov r0, %1\n\t"
      "mov r1, %2\n\t"
      "bkpt 0xab\n\t"
      "mov %0, r0"
      : "=r"(result)
      : "r"(op), "r"(args)
      : "r0", "r1", "memory");
  return result;
}

}  // namespace

int32_t HostOpen(const char* path, bool write) {
  const uint32_t args[3] = {reinterpret_cast<uint32_t>(path),
                            write ? kModeWriteBinary : kModeReadBinary,
                            static_cast<uint32_t>(std::strlen(path))};
  return static_cast<int32_t>(Call(kSysOpen, args));
}

void HostClose(int32_t handle) {
  const uint32_t args[1] = {static_cast<uint32_t>(handle)};
  Call(kSysClose, args);
}

uint32_t HostRead(int32_t handle, void* buffer, uint32_t size) {
  const uint32_t args[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(buffer),
                            size};
  const uint32_t not_read = Call(kSysRead, args);
  return not_read > size ? 0 : size - not_read;
}

bool HostWrite(int32_t handle, const void* buffer, uint32_t size) {
  const uint32_t args[3] = {static_cast<uint32_t>(handle), reinterpret_cast<uint32_t>(buffer),
                            size};
  return Call(kSysWrite, args) == 0;
}

bool HostSeek(int32_t handle, uint32_t position) {
  const uint32_t args[2] = {static_cast<uint32_t>(handle), position};
  return Call(kSysSeek, args) == 0;
}

void HostPrint(const char* text) { Call(kSysWrite0, text); }

void HostPrintU32(const char* label, uint32_t value) {
  char digits[12];
  int n = 0;
  do {
    digits[n++] = static_cast<char>('0' + value % 10);
    value /= 10;
  } while (value != 0 && n < 11);
  char line[96];
  size_t len = std::strlen(label);
  if (len > sizeof line - 14) len = sizeof line - 14;
  std::memcpy(line, label, len);
  while (n > 0) line[len++] = digits[--n];
  line[len++] = '\n';
  line[len] = '\0';
  HostPrint(line);
}

bool HostCommandLine(char* buffer, uint32_t size) {
  uint32_t args[2] = {reinterpret_cast<uint32_t>(buffer), size};
  return Call(kSysGetCmdline, args) == 0;
}

void HostExit(uint32_t status) {
  const uint32_t args[2] = {kAdpStoppedApplicationExit, status};
  for (;;) Call(kSysExitExtended, args);
}

}  // namespace ankletune::firmware
