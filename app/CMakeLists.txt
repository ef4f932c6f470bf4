# app/: the `ankletune` executable. Every app/cmd_*.cpp registers one command.
file(GLOB ANKLETUNE_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(ankletune ${ANKLETUNE_APP_SOURCES})
ankletune_target_defaults(ankletune)
set(libs CLI11::CLI11 nlohmann_json::nlohmann_json)
foreach(folder controllers datasets gait ident sim tuning deploy reports)
  if(TARGET ankletune_${folder})
    list(APPEND libs ankletune::${folder})
  endif()
endforeach()
target_link_libraries(ankletune PRIVATE ${libs})
if(ANKLETUNE_HAVE_MPI)
  # libmpi first among the shared libraries: Ipopt's sequential MUMPS
  # (libdmumps_seq) exports stub MPI_Init/MPI_Comm_rank/MPI_Finalize, which
  # would otherwise shadow OpenMPI's.
  get_target_property(ankletune_mpi_libs MPI::MPI_C INTERFACE_LINK_LIBRARIES)
  target_link_options(ankletune PRIVATE -Wl,--no-as-needed ${ankletune_mpi_libs})
endif()
