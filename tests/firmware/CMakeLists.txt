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
target_link_libraries(firmware_golden_tool PRIVATE ankletune_firmware_golden ankletune::datasets)

# The push replay: the same device loop as the firmware, on the host.
add_library(ankletune_firmware_push_replay STATIC ${CMAKE_SOURCE_DIR}/firmware/push_replay.cpp)
ankletune_target_defaults(ankletune_firmware_push_replay)
target_compile_options(ankletune_firmware_push_replay PRIVATE -ffp-contract=off)
target_link_libraries(ankletune_firmware_push_replay PUBLIC ankletune::controllers)

add_executable(firmware_push_tool push_tool.cpp)
ankletune_target_defaults(firmware_push_tool)
target_compile_options(firmware_push_tool PRIVATE -ffp-contract=off)
target_link_libraries(firmware_push_tool PRIVATE ankletune_firmware_push_replay
                      ankletune_firmware_golden ankletune::deploy ankletune::datasets)

# The tests, in order: build (fixture), golden trajectories, push replays,
# the no-heap link rule.
set(ANKLETUNE_FIRMWARE_WORK ${CMAKE_BINARY_DIR}/test_tmp/firmware)
set(ANKLETUNE_FIRMWARE_TEST ${CMAKE_CURRENT_SOURCE_DIR}/firmware_test.sh)
add_test(NAME firmware_build
         COMMAND ${ANKLETUNE_FIRMWARE_TEST} build ${ANKLETUNE_FIRMWARE_WORK} ${CMAKE_SOURCE_DIR}
                 $<TARGET_FILE:ankletune> $<TARGET_FILE:firmware_push_tool>)
set_tests_properties(firmware_build PROPERTIES FIXTURES_SETUP firmware_elfs LABELS firmware
                     TIMEOUT 1200)
add_test(NAME firmware_golden_bit_for_bit
         COMMAND ${ANKLETUNE_FIRMWARE_TEST} golden ${ANKLETUNE_FIRMWARE_WORK}
                 $<TARGET_FILE:firmware_golden_tool>)
set(ANKLETUNE_FIRMWARE_REPLAYS firmware_golden_bit_for_bit)
foreach(mutation none drop-segment flip-segment flip-commit truncate)
  add_test(NAME firmware_push_replay_${mutation}
           COMMAND ${ANKLETUNE_FIRMWARE_TEST} push ${ANKLETUNE_FIRMWARE_WORK}
                   $<TARGET_FILE:firmware_push_tool> ${mutation})
  list(APPEND ANKLETUNE_FIRMWARE_REPLAYS firmware_push_replay_${mutation})
endforeach()
set_tests_properties(${ANKLETUNE_FIRMWARE_REPLAYS} PROPERTIES FIXTURES_REQUIRED firmware_elfs
                     LABELS firmware TIMEOUT 600)
add_test(NAME firmware_step_instruction_budget
         COMMAND ${ANKLETUNE_FIRMWARE_TEST} budget ${ANKLETUNE_FIRMWARE_WORK}
                 $<TARGET_FILE:firmware_golden_tool>)
set_tests_properties(firmware_step_instruction_budget PROPERTIES FIXTURES_REQUIRED firmware_elfs
                     LABELS firmware TIMEOUT 600)
add_test(NAME firmware_no_heap_link
         COMMAND ${ANKLETUNE_FIRMWARE_TEST} no-heap ${ANKLETUNE_FIRMWARE_WORK} ${CMAKE_SOURCE_DIR})
set_tests_properties(firmware_no_heap_link PROPERTIES FIXTURES_REQUIRED firmware_elfs
                     LABELS firmware TIMEOUT 900)
