# Firmware on a Cortex-M7 in QEMU (firmware/README.md): the firmware project
# is configured and built by the first test (fixture firmware_elfs), the host
# tools below record what the firmware must reproduce and compare.
add_library(ankletune_firmware_golden STATIC golden_trajectory.cpp)
ankletune_target_defaults(ankletune_firmware_golden)
target_link_libraries(ankletune_firmware_golden PUBLIC ankletune::controllers
                      ankletune_controllers_test_plant)
# The host run must round like the firmware's (cmake/arm-none-eabi.cmake).
target_compile_options(ankletune_firmware_golden PRIVATE -ffp-contract=off)

add_executable(firmware_golden_tool golden_tool.cpp)
ankletune_target_defaults(firmware_golden_tool)
target_compile_options(firmware_golden_tool PRIVATE -ffp-contract=off)
target_link_libraries(firmware_golden_tool PRIVATE ankletune_firmware_golden)
