// ARM semihosting (ARM "Semihosting for AArch32 and AArch64", v3.0): the
// debug channel QEMU serves with `-semihosting-config enable=on,target=native`.
// On M-profile a call is `BKPT 0xAB` with the operation in r0 and a pointer
// to its argument block in r1; the result comes back in r0. The firmware
// reads its input files, writes its outputs and reports its exit status
// through it (no UART driver, no vendor HAL).
#ifndef ANKLETUNE_FIRMWARE_SEMIHOSTING_H_
#define ANKLETUNE_FIRMWARE_SEMIHOSTING_H_

#include <cstdint>

namespace ankletune::firmware {

// Opens a host file; mode "rb" or "wb". Returns a handle >= 0, or -1.
int32_t HostOpen(const char* path, bool write);
void HostClose(int32_t handle);
// Reads up to size bytes; returns the number read (0 at the end of file).
uint32_t HostRead(int32_t handle, void* buffer, uint32_t size);
// Moves to an absolute byte position; false on failure.
bool HostSeek(int32_t handle, uint32_t position);
// Writes all bytes; false when the host wrote fewer.
bool HostWrite(int32_t handle, const void* buffer, uint32_t size);
// Text to the host console (stderr of QEMU's semihosting console).
void HostPrint(const char* text);
void HostPrintU32(const char* label, uint32_t value);
// The program's command line as QEMU passes it (`-semihosting-config
// ...,arg=prog,arg=a,arg=b`): "prog a b". Returns false if it does not fit.
bool HostCommandLine(char* buffer, uint32_t size);
// Ends the emulation with this exit status (SYS_EXIT_EXTENDED with
// ADP_Stopped_ApplicationExit: QEMU exits with `status`).
[[noreturn]] void HostExit(uint32_t status);

}  // namespace ankletune::firmware

#endif  // ANKLETUNE_FIRMWARE_SEMIHOSTING_H_
