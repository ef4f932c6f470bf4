// The parameter set the firmware boots with: the C header written by
// `ankletune export --format header`, compiled in (firmware/CMakeLists.txt,
// ANKLETUNE_FIRMWARE_PARAMETER_HEADER).
#ifndef ANKLETUNE_FIRMWARE_BOOT_PARAMETER_SET_H_
#define ANKLETUNE_FIRMWARE_BOOT_PARAMETER_SET_H_

#include <cstdint>

namespace ankletune::firmware {

const uint8_t* BootImage();
uint32_t BootImageSize();
uint32_t BootGeneration();

}  // namespace ankletune::firmware

#endif  // ANKLETUNE_FIRMWARE_BOOT_PARAMETER_SET_H_
