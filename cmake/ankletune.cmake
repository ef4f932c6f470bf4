# Project-wide compile flags and the helpers every folder uses to declare
# libraries, tests and benchmarks.

set(ANKLETUNE_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
    -Wcast-align -Woverloaded-virtual -Wdouble-promotion
    -Wformat=2 -Wimplicit-fallthrough)
if(ANKLETUNE_WERROR)
  list(APPEND ANKLETUNE_WARNINGS -Werror)
endif()

if(ANKLETUNE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Applies the project's warnings and include roots to one target.
function(ankletune_target_defaults target)
  target_compile_options(${target} PRIVATE ${ANKLETUNE_WARNINGS})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
    $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
endfunction()

# ankletune_add_library(NAME <folder> SOURCES ... [DEPS ...] [PRIVATE_DEPS ...])
# Creates target ankletune_<folder> (alias ankletune::<folder>).
# A folder without sources yet is an INTERFACE library, so dependents link.
function(ankletune_add_library)
  cmake_parse_arguments(A "" "NAME" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT A_SOURCES)
    add_library(ankletune_${A_NAME} INTERFACE)
    add_library(ankletune::${A_NAME} ALIAS ankletune_${A_NAME})
    target_include_directories(ankletune_${A_NAME} INTERFACE
      $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}>
      $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
    target_link_libraries(ankletune_${A_NAME} INTERFACE ${A_DEPS})
    return()
  endif()
  add_library(ankletune_${A_NAME} STATIC ${A_SOURCES})
  add_library(ankletune::${A_NAME} ALIAS ankletune_${A_NAME})
  ankletune_target_defaults(ankletune_${A_NAME})
  target_link_libraries(ankletune_${A_NAME} PUBLIC ${A_DEPS} PRIVATE ${A_PRIVATE_DEPS})
endfunction()

# ankletune_add_test(NAME <name> SOURCES ... [LIBS ...] [LABELS ...] [TIMEOUT s])
# One GoogleTest binary; each TEST is registered with ctest. Tests see
# ANKLETUNE_SOURCE_DIR and ANKLETUNE_REALDATA_DIR as string macros.
function(ankletune_add_test)
  cmake_parse_arguments(A "" "NAME;TIMEOUT" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 600)
  endif()
  add_executable(${A_NAME} ${A_SOURCES})
  ankletune_target_defaults(${A_NAME})
  target_link_libraries(${A_NAME} PRIVATE ${A_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${A_NAME} PRIVATE
    ANKLETUNE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ANKLETUNE_REALDATA_DIR="${ANKLETUNE_REALDATA_DIR}"
    ANKLETUNE_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(${A_NAME} DISCOVERY_MODE PRE_TEST
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
    PROPERTIES LABELS "${A_LABELS}" TIMEOUT ${A_TIMEOUT})
endfunction()

# ankletune_add_bench(NAME <name> SOURCES ... [LIBS ...])
function(ankletune_add_bench)
  cmake_parse_arguments(A "" "NAME" "SOURCES;LIBS" ${ARGN})
  add_executable(${A_NAME} ${A_SOURCES})
  ankletune_target_defaults(${A_NAME})
  target_link_libraries(${A_NAME} PRIVATE ${A_LIBS} benchmark::benchmark)
  target_compile_definitions(${A_NAME} PRIVATE
    ANKLETUNE_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    ANKLETUNE_REALDATA_DIR="${ANKLETUNE_REALDATA_DIR}")
endfunction()
