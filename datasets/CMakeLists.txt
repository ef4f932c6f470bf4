# datasets/: session and sweep formats, validation, synthetic generators.
file(GLOB_RECURSE ANKLETUNE_DATASETS_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME datasets
  SOURCES ${ANKLETUNE_DATASETS_SOURCES}
  DEPS nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
