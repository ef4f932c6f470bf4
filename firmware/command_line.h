// The firmware's arguments, from the semihosting command line
// ("prog arg1 arg2 ..."; QEMU -semihosting-config ...,arg=prog,arg=arg1).
// Fixed buffer, no heap; arguments may not contain spaces.
#ifndef ANKLETUNE_FIRMWARE_COMMAND_LINE_H_
#define ANKLETUNE_FIRMWARE_COMMAND_LINE_H_

#include <cstdint>

namespace ankletune::firmware {

class CommandLine {
 public:
  // Reads and splits the command line; ok() is false if it does not fit.
  CommandLine();
  bool ok() const { return ok_; }
  int count() const { return count_; }
  // Argument i (0 is the program name); "" beyond count().
  const char* arg(int i) const { return i < count_ ? args_[i] : ""; }

 private:
  static constexpr int kMaxArgs = 8;
  char buffer_[256];
  const char* args_[kMaxArgs];
  int count_ = 0;
  bool ok_ = false;
};

}  // namespace ankletune::firmware

#endif  // ANKLETUNE_FIRMWARE_COMMAND_LINE_H_
