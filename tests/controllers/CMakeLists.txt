ankletune_add_folder_tests(controllers LIBS ankletune::controllers)
