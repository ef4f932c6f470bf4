# ident/: Ceres fits: moment LUT surface, its inversions, quasi-stiffness.
file(GLOB_RECURSE ANKLETUNE_IDENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME ident
  SOURCES ${ANKLETUNE_IDENT_SOURCES}
  DEPS ankletune::gait ankletune::datasets ankletune::controllers Ceres::ceres Eigen3::Eigen)
