# Bounded libFuzzer run of the CSV readers of tnav (tests/fuzz/fuzz_csv.cpp; clang, fuzzer+address+undefined).
# Skipped (exit 77) when clang++ or its libFuzzer runtime is missing. TETRANAV_CSV_FUZZ_SECONDS sets the duration.
set(TETRANAV_CSV_FUZZ_SECONDS 20 CACHE STRING "Duration of the bounded CSV fuzz run in ctest (s)")
add_test(NAME host_sim.csv_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz_csv.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/fuzz_csv
                 ${TETRANAV_CSV_FUZZ_SECONDS})
set_tests_properties(host_sim.csv_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once)
