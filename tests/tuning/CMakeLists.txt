ankletune_add_folder_tests(tuning LIBS ankletune::tuning SLOW sim_tuning_test tune_resume_test)
