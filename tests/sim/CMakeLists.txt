ankletune_add_folder_tests(sim LIBS ankletune::sim ankletune::gait ankletune::ident)
