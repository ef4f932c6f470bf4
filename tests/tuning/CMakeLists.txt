ankletune_add_folder_tests(tuning LIBS ankletune::tuning SLOW sim_tuning_test tune_resume_test)
if(ANKLETUNE_HAVE_MPI)
  target_compile_definitions(tuning_mpi_tune_test PRIVATE ANKLETUNE_MPIEXEC="${ANKLETUNE_MPIEXEC}")
endif()
if(ANKLETUNE_HAVE_MPI)
  # A real one-node Slurm (munged, slurmctld, slurmd) runs the --emit-slurm
  # script, requeued in the middle.
  add_test(NAME tuning_slurm_requeue
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_requeue_test.sh $<TARGET_FILE:ankletune>)
  set_tests_properties(tuning_slurm_requeue PROPERTIES LABELS tuning TIMEOUT 300)
endif()
