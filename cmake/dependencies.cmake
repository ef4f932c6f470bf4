# Every third-party dependency is found here, once, from the Debian packages
# that scripts/setup installs. Folders link the imported targets by name.
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)       # Eigen3::Eigen
find_package(Ceres 2.1 REQUIRED)                  # Ceres::ceres
find_package(nlohmann_json 3 REQUIRED)            # nlohmann_json::nlohmann_json
find_package(CLI11 REQUIRED)                      # CLI11::CLI11
find_package(tomlplusplus 3 REQUIRED)             # tomlplusplus::tomlplusplus
find_package(nanoflann REQUIRED)                  # nanoflann::nanoflann
find_package(Qhull QUIET)                         # mujoco's config needs it
find_package(mujoco 2.2 REQUIRED)                 # mujoco::mujoco
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)   # PkgConfig::IPOPT
find_package(Boost 1.74 REQUIRED)                 # Boost::headers (Boost.Math)
# MPI (OpenMPI from Debian) runs `ankletune tune` across ranks; without it the
# build still works, on threads only, and `--version` says so.
option(ANKLETUNE_WITH_MPI "Build MPI execution of tuning jobs if MPI is found" ON)
set(ANKLETUNE_HAVE_MPI OFF)
if(ANKLETUNE_WITH_MPI AND NOT ANKLETUNE_CONTROLLERS_ONLY)
  find_package(MPI COMPONENTS C)                  # MPI::MPI_C
  if(MPI_C_FOUND)
    set(ANKLETUNE_HAVE_MPI ON)
    find_program(ANKLETUNE_MPIEXEC NAMES mpirun mpiexec)
  endif()
endif()
message(STATUS "ankletune: MPI execution ${ANKLETUNE_HAVE_MPI}")
if(ANKLETUNE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(ANKLETUNE_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
if(ANKLETUNE_BUILD_TESTS OR ANKLETUNE_BUILD_BENCH)
  # Peers of the tuning search in bench/ and tests/ only; never the tool's.
  # Debian ships the C and the C++ library under one package name; the C++
  # one's configuration defines NLopt::nlopt_cxx.
  find_package(NLopt 2.7 REQUIRED CONFIG
    HINTS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx)   # NLopt::nlopt_cxx
endif()
