# reports/: HTML/SVG report and Markdown tables.
file(GLOB_RECURSE ANKLETUNE_REPORTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
ankletune_add_library(NAME reports
  SOURCES ${ANKLETUNE_REPORTS_SOURCES}
  DEPS ankletune::gait ankletune::ident ankletune::tuning ankletune::datasets nlohmann_json::nlohmann_json)
