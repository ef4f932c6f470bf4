# sim_status: the walker's figures per controller x terrain cell, as
# sim/README.md quotes them (see examples/README.md).
add_executable(sim_status sim_status.cpp)
target_link_libraries(sim_status PRIVATE ankletune::sim)
# sim_findings: the paper's qualitative findings on the walker (quasi-
# stiffness curve shape, MOS direction of the AC's effect per terrain).
add_executable(sim_findings sim_findings.cpp)
target_link_libraries(sim_findings PRIVATE ankletune::sim ankletune::gait ankletune::ident)
