# controllers/: the embedded module. C++17 standard library only; builds alone.
file(GLOB ANKLETUNE_CONTROLLERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME controllers SOURCES ${ANKLETUNE_CONTROLLERS_SOURCES})
# Same floating-point rules as the firmware build (cmake/arm-none-eabi.cmake):
# no fused multiply-add, no fast-math, so host and Cortex-M7 agree bit for bit.
target_compile_options(ankletune_controllers PRIVATE -ffp-contract=off -fno-fast-math)
