ankletune_add_folder_tests(datasets LIBS ankletune::datasets)
