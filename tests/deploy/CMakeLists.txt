ankletune_add_folder_tests(deploy LIBS ankletune::deploy)
