ankletune_add_folder_tests(gait LIBS ankletune::gait)
