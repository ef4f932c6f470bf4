# sim_status: the walker's figures per controller x terrain cell, as
# sim/README.md quotes them (see examples/README.md).
add_executable(sim_status sim_status.cpp)
target_link_libraries(sim_status PRIVATE ankletune::sim)
# sim_findings: the paper's qualitative findings on the walker (quasi-
# stiffness curve shape, MOS direction of the AC's effect per terrain).
add_executable(sim_findings sim_findings.cpp)
target_link_libraries(sim_findings PRIVATE ankletune::sim ankletune::gait ankletune::ident)
# ankle_energetics: a person's ankle power and work per stride (Moore et
# al. 2015) beside the simulated prosthetic ankle's, every 2 % of the stride.
add_executable(ankle_energetics ankle_energetics.cpp)
target_link_libraries(ankle_energetics PRIVATE ankletune::sim ankletune::datasets)
target_compile_definitions(ankle_energetics PRIVATE ANKLETUNE_REALDATA_DIR="${ANKLETUNE_REALDATA_DIR}")
