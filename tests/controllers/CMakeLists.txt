# Host-only series-elastic plant shared by the closed-loop tests; it is not
# part of the embedded library.
add_library(ankletune_controllers_test_plant STATIC sea_plant.cpp)
ankletune_target_defaults(ankletune_controllers_test_plant)
target_link_libraries(ankletune_controllers_test_plant PUBLIC ankletune::controllers)

ankletune_add_folder_tests(controllers LIBS ankletune::controllers ankletune_controllers_test_plant)

# Embedded rules: the controllers/ sources compiled again with
# -fno-exceptions -fno-rtti, driven by a program built the same way.
file(GLOB ANKLETUNE_CONTROLLERS_EMBEDDED_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/controllers/*.cpp)
add_executable(controllers_embedded_rules embedded_rules_main.cpp
               ${ANKLETUNE_CONTROLLERS_EMBEDDED_SOURCES})
ankletune_target_defaults(controllers_embedded_rules)
target_compile_options(controllers_embedded_rules PRIVATE -fno-exceptions -fno-rtti)
add_test(NAME controllers_embedded_rules COMMAND controllers_embedded_rules)
set_tests_properties(controllers_embedded_rules PROPERTIES LABELS controllers TIMEOUT 120)
