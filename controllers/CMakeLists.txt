# controllers/: the embedded module. C++17 standard library only; builds alone.
file(GLOB ANKLETUNE_CONTROLLERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME controllers SOURCES ${ANKLETUNE_CONTROLLERS_SOURCES})
