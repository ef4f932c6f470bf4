#include "firmware/semihosting.h"
#include <cmath>
extern "C" int FirmwareMain() { ankletune::firmware::HostPrint("hello\n"); volatile float x = 0.5f; ankletune::firmware::HostPrintU32("v=", (unsigned)(std::atan2(x, 0.3f)*1000)); return 3; }
