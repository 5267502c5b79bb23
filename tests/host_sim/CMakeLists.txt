# Tests that call a tnav subcommand's functions directly link that subcommand's source (the tnav executable's
# sources are not in a library).
target_sources(test_host_sim_tnav_ins_broad PRIVATE ${CMAKE_SOURCE_DIR}/host_sim/tools/tnav_ins_broad.cpp)
