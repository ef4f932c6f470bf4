# One GoogleTest binary per tests/<folder>/<unit>_test.cpp. Each folder's
# CMakeLists.txt calls ankletune_add_folder_tests(<folder> LIBS ...).
# Units named in SLOW (whole simulated jobs) get a 30-minute ctest timeout
# instead of 10 minutes.
function(ankletune_add_folder_tests folder)
  cmake_parse_arguments(A "" "" "LIBS;SLOW" ${ARGN})
  file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
  foreach(src ${tests})
    get_filename_component(unit ${src} NAME_WE)
    set(timeout 600)
    if(unit IN_LIST A_SLOW)
      set(timeout 1800)
    endif()
    ankletune_add_test(NAME ${folder}_${unit} SOURCES ${src}
      LIBS ${A_LIBS} LABELS ${folder} TIMEOUT ${timeout})
  endforeach()
endfunction()

foreach(dir controllers datasets gait ident sim tuning deploy reports app e2e firmware)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
