# Host side of every interface (simulated clock, recorded-stream replay, device models) and host tools.
find_library(GEOGRAPHICLIB_LIBRARY GeographicLib REQUIRED)
find_path(GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/Geocentric.hpp REQUIRED)

# tn_host_models: register-level device models behind the drivers/bus interfaces (they need drivers/bus only;
# the driver tests link them without the application).
add_library(tn_host_models STATIC
  models/adc101s021_model.cpp models/ds1620_model.cpp models/eeprom24_model.cpp models/flash_sector_model.cpp
  models/hmc5883l_model.cpp models/mcp3204_model.cpp models/pin_net.cpp models/scp1000_model.cpp
  models/sht11_model.cpp)
target_link_libraries(tn_host_models PUBLIC tn_drivers PRIVATE tn_warnings)
add_library(tn_host_models_root INTERFACE)
tn_include_root(tn_host_models_root host_sim/models)
target_link_libraries(tn_host_models PUBLIC tn_host_models_root)

# tn_host_sim: host implementations of the other interfaces (simulated platform, storage, replay, recordings).
add_library(tn_host_sim STATIC
  file_storage.cpp panel_protocol.cpp recording_io.cpp replay_feed.cpp sim_platform.cpp synth_faults.cpp
  sensor_encode.cpp synth_recording.cpp telemetry_port.cpp)
target_link_libraries(tn_host_sim PUBLIC tn_host_models tn_app tn_drivers tn_calib tn_math ${GEOGRAPHICLIB_LIBRARY}
                      PRIVATE tn_warnings)
target_include_directories(tn_host_sim SYSTEM PUBLIC ${GEOGRAPHICLIB_INCLUDE_DIR})
tn_include_root(tn_host_sim host_sim)

# tn_flightlog: the autopilots' flight logs (ArduPilot DataFlash .bin/.log; PX4 ULog .ulg) read as streams of
# records (flightlog/flight_log.hpp: the records and sink the readers share), and the import into the text set of
# `tnav ins` (docs/flight_logs.md).
add_library(tn_flightlog STATIC flightlog/dataflash_reader.cpp flightlog/flight_import.cpp flightlog/flight_log.cpp
            flightlog/flight_tnr.cpp
            flightlog/ulog_reader.cpp)
target_link_libraries(tn_flightlog PUBLIC tn_host_sim tn_math tn_drivers PRIVATE tn_warnings)
tn_include_root(tn_flightlog host_sim)

add_executable(tetranav-sim sim_main.cpp)
target_link_libraries(tetranav-sim PRIVATE tn_host_sim tn_warnings)

# tnav: host tool; each host_sim/tools/tnav_<command>.cpp registers one subcommand (see tools/tnav_command.hpp),
# so the file names are the command list: this glob is deliberate (like the console commands' and the tests').
file(GLOB tnav_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/*.cpp)
# tnav ins's BROAD runner and its cross-validation (no subcommand of their own: tnav_ins.cpp calls them) are
# compiled once, as objects that tnav and their tests (tests/host_sim/CMakeLists.txt) link.
set(tnav_broad_srcs ${CMAKE_CURRENT_SOURCE_DIR}/tools/tnav_ins_broad.cpp ${CMAKE_CURRENT_SOURCE_DIR}/tools/tnav_ins_broad_cv.cpp)
list(REMOVE_ITEM tnav_srcs ${tnav_broad_srcs})
add_library(tn_tnav_broad OBJECT ${tnav_broad_srcs})
target_link_libraries(tn_tnav_broad PUBLIC tn_host_sim tn_flightlog tn_ins PRIVATE tn_warnings)
add_executable(tnav ${tnav_srcs})
target_link_libraries(tnav PRIVATE tn_tnav_broad tn_host_sim tn_flightlog tn_ins ${GEOGRAPHICLIB_LIBRARY} tn_warnings)
target_include_directories(tnav SYSTEM PRIVATE ${GEOGRAPHICLIB_INCLUDE_DIR})
# TETRANAV_TNAV_FROM=PATH (the host-asan preset: the host preset's tnav): the tests run that tnav, which
# bin/tnav links to, instead of building the sanitized tnav (its tool sources are the heaviest objects of the
# sanitizer build: tnav_calibrate_array.cpp alone takes 2 CPU-minutes). The test executables, the libraries and tetranav-sim stay sanitized; the sanitized tnav
# is built and its tests run by toolchain/test_asan_tnav.sh (README, docs/performance.md).
set(TETRANAV_TNAV_FROM "" CACHE FILEPATH "An existing tnav the tests run instead of building it (host-asan)")
if(TETRANAV_TNAV_FROM)
  set_target_properties(tnav PROPERTIES EXCLUDE_FROM_ALL ON)
  add_custom_target(tnav_from ALL
                    COMMAND sh -c "test -x '${TETRANAV_TNAV_FROM}' || { echo 'TETRANAV_TNAV_FROM: no executable \
${TETRANAV_TNAV_FROM} (build the host preset first)' >&2; exit 1; }"
                    COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_BINARY_DIR}/bin
                    COMMAND ${CMAKE_COMMAND} -E create_symlink ${TETRANAV_TNAV_FROM} ${CMAKE_BINARY_DIR}/bin/tnav
                    VERBATIM)
endif()
