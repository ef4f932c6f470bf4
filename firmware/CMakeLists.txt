# Firmware build of controllers/ for a Cortex-M7 (ARM MPS2 AN500 as QEMU 7.2
# emulates it): a separate CMake project, so the host build is unchanged.
#
#   cmake -S firmware -B build-firmware -G Ninja \
#         -DCMAKE_TOOLCHAIN_FILE=$PWD/cmake/arm-none-eabi.cmake \
#         -DANKLETUNE_FIRMWARE_PARAMETER_HEADER=factory_set.h
#   cmake --build build-firmware
#
# The ELFs (firmware/README.md): golden_replay.elf, push_replay.elf,
# step_cost.elf, and heap_probe.elf (built only to prove the no-heap link
# rule: it must fail to link; see tests/firmware).
cmake_minimum_required(VERSION 3.20)
project(ankletune_firmware C CXX)

if(NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "firmware/: configure with -DCMAKE_TOOLCHAIN_FILE=<repo>/cmake/arm-none-eabi.cmake")
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O2 as the host Release build (-O3 there; optimisation level does not
# change float results under -ffp-contract=off and no -ffast-math).
set(CMAKE_CXX_FLAGS_RELEASE "-O2")

get_filename_component(ANKLETUNE_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
set(ANKLETUNE_FIRMWARE_PARAMETER_HEADER "" CACHE FILEPATH
    "C header written by `ankletune export --format header`: the set compiled in as the boot set")
option(ANKLETUNE_FIRMWARE_HEAP_PROBE "Also build heap_probe.elf (must fail to link)" OFF)

set(ANKLETUNE_FIRMWARE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion
    -Wcast-align -Wnon-virtual-dtor -Werror)

# controllers/ exactly as the host compiles it (same sources, same
# floating-point flags from the toolchain file).
file(GLOB ANKLETUNE_FIRMWARE_CONTROLLERS_SOURCES CONFIGURE_DEPENDS ${ANKLETUNE_ROOT}/controllers/*.cpp)
add_library(controllers STATIC ${ANKLETUNE_FIRMWARE_CONTROLLERS_SOURCES})
target_include_directories(controllers PUBLIC ${ANKLETUNE_ROOT})
target_compile_options(controllers PRIVATE ${ANKLETUNE_FIRMWARE_WARNINGS})

# Startup, semihosting, stack painting, cycle counter: linked into every ELF.
add_library(runtime OBJECT startup.cpp semihosting.cpp stack_paint.cpp cycle_counter.cpp
            command_line.cpp host_file.cpp)
target_include_directories(runtime PUBLIC ${ANKLETUNE_ROOT})
target_compile_options(runtime PRIVATE ${ANKLETUNE_FIRMWARE_WARNINGS})

# Everything that would need a heap or exceptions, wrapped without a
# definition of the wrapper: one reference anywhere fails the link with
# "undefined reference to `__wrap_malloc'" (or operator new, ...).
set(ANKLETUNE_FIRMWARE_POISONED malloc free calloc realloc _malloc_r _free_r _calloc_r
    _realloc_r _sbrk _sbrk_r _Znwj _Znaj _ZdlPv _ZdaPv _ZdlPvj _ZdaPvj
    __cxa_allocate_exception __cxa_throw __cxa_begin_catch _Unwind_Resume)
set(ANKLETUNE_FIRMWARE_LINK_OPTIONS -T${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
foreach(sym ${ANKLETUNE_FIRMWARE_POISONED})
  list(APPEND ANKLETUNE_FIRMWARE_LINK_OPTIONS -Wl,--wrap=${sym})
endforeach()

# ankletune_firmware_elf(<name> <sources...>): <name>.elf with a linker map
# and its size printed after the link.
function(ankletune_firmware_elf name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:runtime>)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf")
  target_include_directories(${name} PRIVATE ${ANKLETUNE_ROOT} ${CMAKE_CURRENT_BINARY_DIR}/generated)
  target_compile_options(${name} PRIVATE ${ANKLETUNE_FIRMWARE_WARNINGS})
  target_link_libraries(${name} PRIVATE controllers m)
  target_link_options(${name} PRIVATE ${ANKLETUNE_FIRMWARE_LINK_OPTIONS}
                      -Wl,-Map=${CMAKE_CURRENT_BINARY_DIR}/${name}.map)
  set_target_properties(${name} PROPERTIES LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mps2_an500.ld)
  add_custom_command(TARGET ${name} POST_BUILD
                     COMMAND ${CMAKE_SIZE} $<TARGET_FILE:${name}> VERBATIM)
endfunction()

# The compiled-in parameter set: the exported C header, included by
# boot_parameter_set.cpp through this fixed name.
if(ANKLETUNE_FIRMWARE_PARAMETER_HEADER)
  configure_file(${ANKLETUNE_FIRMWARE_PARAMETER_HEADER}
                 ${CMAKE_CURRENT_BINARY_DIR}/generated/ankletune_boot_parameter_set.h COPYONLY)
  set(ANKLETUNE_FIRMWARE_HAVE_BOOT_SET ON)
endif()

ankletune_firmware_elf(golden_replay golden_replay_main.cpp)
ankletune_firmware_elf(step_cost step_cost_main.cpp)
if(ANKLETUNE_FIRMWARE_HAVE_BOOT_SET)
  ankletune_firmware_elf(push_replay push_replay_main.cpp push_replay.cpp boot_parameter_set.cpp)
endif()
if(ANKLETUNE_FIRMWARE_HEAP_PROBE)
  ankletune_firmware_elf(heap_probe heap_probe_main.cpp)
endif()
