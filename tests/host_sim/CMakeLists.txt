# The instrument panel in a real browser (docs/panel.md): Debian's chromium + chromium-driver driven by
# python3-selenium (Debian's /usr/bin/python3, which has the python3-selenium package). Label once: it runs in
# the host preset only. The screenshot goes to the build tree; docs/images/panel.png is made by the same script.
find_program(TETRANAV_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(TETRANAV_DEBIAN_PYTHON AND TARGET tnav AND TARGET tetranav-sim)
  add_test(NAME host_sim.panel_browser
           COMMAND ${TETRANAV_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/panel_browser_test.py
                   --tnav $<TARGET_FILE:tnav> --sim $<TARGET_FILE:tetranav-sim>
                   --screenshot ${CMAKE_BINARY_DIR}/panel.png)
  set_tests_properties(host_sim.panel_browser PROPERTIES TIMEOUT 300 LABELS once COST 24
                       ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0;UBSAN_OPTIONS=")
endif()
# Tests that call tnav ins's BROAD functions directly link the objects tnav links (host_sim/CMakeLists.txt,
# tn_tnav_broad), compiled once.
target_link_libraries(test_host_sim_tools_tnav_ins_broad PRIVATE tn_tnav_broad)
target_link_libraries(test_host_sim_tools_tnav_ins_broad_cv PRIVATE tn_tnav_broad)
# Bounded libFuzzer run of the CSV readers of tnav (tests/fuzz/fuzz_csv.cpp; clang, fuzzer+address+undefined).
# Skipped (exit 77) when clang++ or its libFuzzer runtime is missing. TETRANAV_CSV_FUZZ_SECONDS sets the duration.
# 5 s in ctest, like every fuzz run: toolchain/fuzz_long_run.sh runs the seven fuzzers long.
set(TETRANAV_CSV_FUZZ_SECONDS 5 CACHE STRING "Duration of the bounded CSV fuzz run in ctest (s)")
add_test(NAME host_sim.csv_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz_csv.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuzz_csv
                 ${TETRANAV_CSV_FUZZ_SECONDS})
set_tests_properties(host_sim.csv_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once
                     COST ${TETRANAV_CSV_FUZZ_SECONDS})
# Bounded libFuzzer run of the panel's HTTP request parser and WebSocket frame reader (tests/fuzz/fuzz_panel.cpp;
# clang, fuzzer+address+undefined). Skipped (exit 77) without clang++ or its libFuzzer runtime.
set(TETRANAV_PANEL_FUZZ_SECONDS 5 CACHE STRING "Duration of the bounded panel fuzz run in ctest (s)")
add_test(NAME host_sim.panel_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz_panel.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz_panel ${TETRANAV_PANEL_FUZZ_SECONDS})
set_tests_properties(host_sim.panel_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once
                     COST ${TETRANAV_PANEL_FUZZ_SECONDS})
# Bounded libFuzzer run of the stored settings record (tests/fuzz/fuzz_settings.cpp: RecordStore and the
# calibration record decoder; clang, fuzzer+address+undefined). Skipped (exit 77) without clang++ or libFuzzer.
set(TETRANAV_SETTINGS_FUZZ_SECONDS 5 CACHE STRING "Duration of the bounded settings-record fuzz run in ctest (s)")
add_test(NAME host_sim.settings_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz_settings.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz_settings ${TETRANAV_SETTINGS_FUZZ_SECONDS})
set_tests_properties(host_sim.settings_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once
                     COST ${TETRANAV_SETTINGS_FUZZ_SECONDS})
# Bounded libFuzzer run of the ArduPilot DataFlash reader (tests/fuzz/fuzz_dataflash.cpp: binary and text logs,
# the message layer and the record mapping; clang, fuzzer+address+undefined). Skipped (exit 77) without clang++ or
# libFuzzer. TETRANAV_DATAFLASH_FUZZ_SECONDS sets the duration.
set(TETRANAV_DATAFLASH_FUZZ_SECONDS 5 CACHE STRING "Duration of the bounded DataFlash fuzz run in ctest (s)")
add_test(NAME host_sim.dataflash_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz_dataflash.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz_dataflash ${TETRANAV_DATAFLASH_FUZZ_SECONDS})
set_tests_properties(host_sim.dataflash_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once
                     COST ${TETRANAV_DATAFLASH_FUZZ_SECONDS})
# Bounded libFuzzer run of the PX4 ULog reader (tests/fuzz/fuzz_ulog.cpp; clang, fuzzer+address+undefined).
# Skipped (exit 77) without clang++ or its libFuzzer runtime. TETRANAV_ULOG_FUZZ_SECONDS sets the duration.
set(TETRANAV_ULOG_FUZZ_SECONDS 5 CACHE STRING "Duration of the bounded ULog fuzz run in ctest (s)")
add_test(NAME host_sim.ulog_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz_ulog.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz_ulog ${TETRANAV_ULOG_FUZZ_SECONDS})
set_tests_properties(host_sim.ulog_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once
                     COST ${TETRANAV_ULOG_FUZZ_SECONDS})
