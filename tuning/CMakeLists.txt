# tuning/: stability cost, Ipopt problems, tuning jobs.
file(GLOB_RECURSE ANKLETUNE_TUNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME tuning
  SOURCES ${ANKLETUNE_TUNING_SOURCES}
  DEPS ankletune::sim ankletune::ident ankletune::gait ankletune::controllers ankletune::datasets
       PkgConfig::IPOPT Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
