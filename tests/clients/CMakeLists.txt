# Real clients written by others read the unit's telemetry output (docs/telemetry.md): gpsd decodes the NMEA
# 0183 stream on a pseudo-terminal, node-mavlink (npm, tests/clients/package.json, installed by
# toolchain/setup.sh with `npm ci`) decodes the MAVLink 2 stream over UDP; plus the bad-client runs (a pty
# nobody reads, a pty nobody opens, a UDP port nobody listens on). Label `once`: host preset only.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(TETRANAV_NODE NAMES node nodejs)
set(tn_clients ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME clients.gpsd_nmea
         COMMAND ${Python3_EXECUTABLE} ${tn_clients}/gpsd_client_test.py --bin ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(clients.gpsd_nmea PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once COST 17
                     ENVIRONMENT "ASAN_OPTIONS=;UBSAN_OPTIONS=")
if(TETRANAV_NODE)
  add_test(NAME clients.node_mavlink
           COMMAND ${TETRANAV_NODE} ${tn_clients}/mavlink_client_test.js --bin ${CMAKE_BINARY_DIR}/bin
                   --table ${CMAKE_BINARY_DIR}/firmware/generated/mavlink_messages.json)
  set_tests_properties(clients.node_mavlink PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once COST 17)
endif()
add_test(NAME clients.bad_clients
         COMMAND ${Python3_EXECUTABLE} ${tn_clients}/bad_clients_test.py --bin ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(clients.bad_clients PROPERTIES TIMEOUT 300 LABELS once)
