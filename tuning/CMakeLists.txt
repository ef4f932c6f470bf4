# tuning/: stability cost, Ipopt problems, tuning jobs (threads, or MPI ranks).
file(GLOB_RECURSE ANKLETUNE_TUNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(ANKLETUNE_TUNING_MPI_DEPS)
if(ANKLETUNE_HAVE_MPI)
  set(ANKLETUNE_TUNING_MPI_DEPS MPI::MPI_C)
endif()
ankletune_add_library(NAME tuning
  SOURCES ${ANKLETUNE_TUNING_SOURCES}
  DEPS ankletune::sim ankletune::ident ankletune::gait ankletune::controllers ankletune::datasets
       PkgConfig::IPOPT Ceres::ceres Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE_DEPS tomlplusplus::tomlplusplus Boost::headers ${ANKLETUNE_TUNING_MPI_DEPS})
if(ANKLETUNE_HAVE_MPI)
  # The C API only: mpi.h would pull in the removed C++ bindings.
  target_compile_definitions(ankletune_tuning PRIVATE ANKLETUNE_HAVE_MPI=1 OMPI_SKIP_MPICXX=1
                             MPICH_SKIP_MPICXX=1)
endif()
if(ANKLETUNE_HAVE_MPI)
  # libmpi first among the shared libraries of every program linking this
  # one: Ipopt's sequential MUMPS (libdmumps_seq) exports stub MPI_Init,
  # MPI_Comm_rank and MPI_Finalize that would otherwise shadow OpenMPI's.
  get_target_property(ankletune_mpi_libs MPI::MPI_C INTERFACE_LINK_LIBRARIES)
  target_link_options(ankletune_tuning INTERFACE -Wl,--no-as-needed ${ankletune_mpi_libs})
endif()
