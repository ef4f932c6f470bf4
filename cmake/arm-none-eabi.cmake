# CMake toolchain file for the Cortex-M7 firmware build (firmware/): Debian's
# gcc-arm-none-eabi with libnewlib-arm-none-eabi (newlib-nano), hard-float
# FPv5 double-precision FPU as on the mps2-an500 board QEMU emulates.
#
#   cmake -S firmware -B build-firmware -G Ninja \
#         -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake
#
# Floating-point flags that the bit-for-bit comparison with the host build
# depends on (controllers/CMakeLists.txt uses the same on the host):
#   -ffp-contract=off   no fused multiply-add: the FPv5 has VFMA, x86-64's
#                       baseline has none, and a fused a*b+c rounds once
#                       where the host rounds twice;
#   no -ffast-math      (nor -freciprocal-math, -funsafe-math-optimizations):
#                       every float operation stays the IEEE 754 one written;
#   -fno-math-errno     harmless for the result bits (sqrtf becomes VSQRT).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_CXX_COMPILER arm-none-eabi-g++)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy)
set(CMAKE_SIZE arm-none-eabi-size)

set(ANKLETUNE_ARM_CPU_FLAGS "-mcpu=cortex-m7 -mfpu=fpv5-d16 -mfloat-abi=hard -mthumb")
set(ANKLETUNE_ARM_FP_FLAGS "-ffp-contract=off -fno-fast-math -fno-math-errno")
set(ANKLETUNE_ARM_CODE_FLAGS
    "-ffunction-sections -fdata-sections -fno-common -fstack-usage")
set(CMAKE_C_FLAGS_INIT
    "${ANKLETUNE_ARM_CPU_FLAGS} ${ANKLETUNE_ARM_FP_FLAGS} ${ANKLETUNE_ARM_CODE_FLAGS}")
set(CMAKE_CXX_FLAGS_INIT
    "${ANKLETUNE_ARM_CPU_FLAGS} ${ANKLETUNE_ARM_FP_FLAGS} ${ANKLETUNE_ARM_CODE_FLAGS} -fno-exceptions -fno-rtti -fno-threadsafe-statics -fno-use-cxa-atexit")
set(CMAKE_ASM_FLAGS_INIT "${ANKLETUNE_ARM_CPU_FLAGS}")
# newlib-nano; no start files (firmware/startup.cpp is the reset handler) and
# no libnosys: a call that needs an OS (sbrk, write, ...) fails the link.
set(CMAKE_EXE_LINKER_FLAGS_INIT
    "${ANKLETUNE_ARM_CPU_FLAGS} --specs=nano.specs -nostartfiles -Wl,--gc-sections")

set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
