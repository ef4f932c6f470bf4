# deploy/: parameter files, CAN protocol host side, transports.
file(GLOB_RECURSE ANKLETUNE_DEPLOY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME deploy
  SOURCES ${ANKLETUNE_DEPLOY_SOURCES}
  DEPS ankletune::controllers ankletune::datasets nlohmann_json::nlohmann_json)
