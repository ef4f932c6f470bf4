ankletune_add_folder_tests(tuning LIBS ankletune::tuning SLOW sim_tuning_test)
if(ANKLETUNE_HAVE_MPI)
  target_compile_definitions(tuning_mpi_tune_test PRIVATE ANKLETUNE_MPIEXEC="${ANKLETUNE_MPIEXEC}")
endif()
