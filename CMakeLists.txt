cmake_minimum_required(VERSION 3.20)
project(ankletune VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(ANKLETUNE_WERROR "Treat warnings as errors" ON)
option(ANKLETUNE_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(ANKLETUNE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ANKLETUNE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(ANKLETUNE_CONTROLLERS_ONLY "Build only the embedded controllers/ module" OFF)

# ../shared/realdata sits beside the project root (read-only, never copied in).
set(ANKLETUNE_REALDATA_DIR "${CMAKE_SOURCE_DIR}/../shared/realdata" CACHE PATH
    "Public walking recordings used by tests")

include(cmake/ankletune.cmake)

# controllers/ builds alone: it is what a firmware build takes.
if(EXISTS ${CMAKE_SOURCE_DIR}/controllers/CMakeLists.txt)
  add_subdirectory(controllers)
endif()
if(ANKLETUNE_CONTROLLERS_ONLY)
  return()
endif()

include(cmake/dependencies.cmake)

configure_file(cmake/version.h.in ${CMAKE_BINARY_DIR}/generated/ankletune_version.h @ONLY)

# Folders in dependency order; each is added once it holds real code.
foreach(dir datasets gait ident sim tuning deploy reports app)
  if(EXISTS ${CMAKE_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(ANKLETUNE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ANKLETUNE_BUILD_BENCH AND EXISTS ${CMAKE_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# Small programs whose output sim/README.md quotes.
add_subdirectory(examples)
