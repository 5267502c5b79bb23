# Host side of every interface (simulated clock, recorded-stream replay, device models) and host tools.
find_library(GEOGRAPHICLIB_LIBRARY GeographicLib REQUIRED)
find_path(GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/Geocentric.hpp REQUIRED)

# tn_host_sim: host implementations of the drivers/ interfaces (everything in host_sim/*.cpp but the mains).
file(GLOB sim_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/models/*.cpp)
list(FILTER sim_srcs EXCLUDE REGEX ".*_main\\.cpp$")
set(sim_deps tn_drivers tn_calib tn_math)
if(TARGET tn_app)
  list(APPEND sim_deps tn_app)
endif()
if(sim_srcs)
  add_library(tn_host_sim STATIC ${sim_srcs})
  target_link_libraries(tn_host_sim PUBLIC ${sim_deps} ${GEOGRAPHICLIB_LIBRARY} PRIVATE tn_warnings)
  target_include_directories(tn_host_sim SYSTEM PUBLIC ${GEOGRAPHICLIB_INCLUDE_DIR})
else()
  add_library(tn_host_sim INTERFACE)
  target_link_libraries(tn_host_sim INTERFACE ${sim_deps})
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/sim_main.cpp)
  add_executable(tetranav-sim ${CMAKE_CURRENT_SOURCE_DIR}/sim_main.cpp)
  target_link_libraries(tetranav-sim PRIVATE tn_host_sim tn_warnings)
endif()

# tnav: host tool; each host_sim/tools/tnav_<command>.cpp registers one subcommand (see tools/tnav_command.hpp).
file(GLOB tnav_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
add_executable(tnav ${tnav_srcs})
target_link_libraries(tnav PRIVATE tn_host_sim tn_ins ${GEOGRAPHICLIB_LIBRARY} tn_warnings)
target_include_directories(tnav SYSTEM PRIVATE ${GEOGRAPHICLIB_INCLUDE_DIR})
