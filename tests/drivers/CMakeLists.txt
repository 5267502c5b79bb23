# Bounded libFuzzer run of the NMEA parser and GPS driver byte path (clang, fuzzer+address+undefined sanitizers).
# Skipped (exit 77) when clang++ or its libFuzzer runtime is missing. TETRANAV_FUZZ_SECONDS sets the duration.
# 5 s in ctest, like every fuzz run: toolchain/fuzz_long_run.sh runs the seven fuzzers long.
set(TETRANAV_FUZZ_SECONDS 5 CACHE STRING "Duration of the bounded NMEA fuzz run in ctest (s)")
add_test(NAME drivers.nmea_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuzz_nmea
                 ${TETRANAV_FUZZ_SECONDS})
set_tests_properties(drivers.nmea_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once
                     COST ${TETRANAV_FUZZ_SECONDS})
