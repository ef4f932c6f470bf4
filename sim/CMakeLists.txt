# sim/: MuJoCo gait simulation on compliant terrain driving controllers/.
file(GLOB_RECURSE ANKLETUNE_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME sim
  SOURCES ${ANKLETUNE_SIM_SOURCES}
  DEPS ankletune::controllers ankletune::datasets mujoco::mujoco Threads::Threads
  PRIVATE_DEPS tomlplusplus::tomlplusplus)
