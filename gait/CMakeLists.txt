# gait/: signal processing, gait events and cycles, stability measures.
file(GLOB_RECURSE ANKLETUNE_GAIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME gait
  SOURCES ${ANKLETUNE_GAIT_SOURCES}
  DEPS ankletune::datasets Eigen3::Eigen nanoflann::nanoflann Threads::Threads)
