ankletune_add_folder_tests(reports LIBS ankletune::reports)
