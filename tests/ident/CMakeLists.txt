ankletune_add_folder_tests(ident LIBS ankletune::ident)
