# One Google Benchmark program per bench/<folder>_<topic>_bench.cpp, linked
# against ankletune::<folder> (which brings its own dependencies). Figures go
# to BENCHMARKS.md together with the command that produced them.
file(GLOB benches CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${benches})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX REPLACE "_.*$" "" folder ${name})
  if(NOT TARGET ankletune_${folder})
    message(FATAL_ERROR "bench/${name}.cpp: no library ankletune::${folder}")
  endif()
  ankletune_add_bench(NAME ${name} SOURCES ${src} LIBS ankletune::${folder})
endforeach()
# The optimiser comparison runs NLopt's methods as the search's peers.
target_link_libraries(tuning_optimiser_comparison_bench PRIVATE NLopt::nlopt_cxx)
