# End-to-end tests: the built `ankletune` binary on a reduced demo job
# (skipped when the binary has not been built).
ankletune_add_folder_tests(e2e LIBS ankletune::datasets)
