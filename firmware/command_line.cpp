// Semihosting command line split into arguments (see command_line.h).
#include "firmware/command_line.h"

#include "firmware/semihosting.h"

namespace ankletune::firmware {

CommandLine::CommandLine() : buffer_{}, args_{} {
  ok_ = HostCommandLine(buffer_, sizeof buffer_);
  if (!ok_) return;
  buffer_[sizeof buffer_ - 1] = '\0';
  char* p = buffer_;
  while (*p != '\0' && count_ < kMaxArgs) {
    while (*p == ' ') *p++ = '\0';
    if (*p == '\0') break;
    args_[count_++] = p;
    while (*p != '\0' && *p != ' ') ++p;
  }
}

}  // namespace ankletune::firmware
