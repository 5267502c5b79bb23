# Host tests. Every tests/<dir>/[<sub>/]test_*.cpp becomes one GoogleTest executable test_<dir>[_<sub>]_<name>
# (tests/math/ins/test_filter.cpp -> test_math_ins_filter; ctest names keep the top folder: math.<Suite>.<Case>),
# linked with what that dir tests (TETRANAV_TEST_LIBS_<dir> below; it sees only those libraries' include roots
# and tests/); new test files need no CMake edits. Test data lives in tests/data (with licences).
find_package(GTest REQUIRED)
find_library(GEOGRAPHICLIB_LIBRARY GeographicLib REQUIRED)
find_path(GEOGRAPHICLIB_INCLUDE_DIR GeographicLib/Geocentric.hpp REQUIRED)
include(GoogleTest)

# tests/ under its usual spelling (#include "tests/<dir>/x.hpp": shared fixtures, tests/support/ rigs).
add_library(tn_test_root INTERFACE)
tn_include_root(tn_test_root tests)

set(TETRANAV_TEST_LIBS_math tn_math tn_ins)
set(TETRANAV_TEST_LIBS_calib tn_calib tn_math)
set(TETRANAV_TEST_LIBS_drivers tn_drivers tn_host_models)
set(TETRANAV_TEST_LIBS_firmware tn_app tn_host_sim)
set(TETRANAV_TEST_LIBS_host_sim tn_host_sim tn_flightlog tn_ins)
set(TETRANAV_TEST_LIBS_bench tn_math tn_ins tn_calib tn_drivers tn_app_task_rates)

# One precompiled header for every test executable (GoogleTest, Eigen and the standard headers most tests include:
# their parsing was about a quarter of a test source's compile, docs/performance.md "The test command's time:
# where it goes"), built once by tn_test_pch and reused by each test (REUSE_FROM: the same compiler flags
# everywhere; CMake's -Winvalid-pch with -Werror makes a PCH the compiler cannot use an error, not a silent
# slowdown). Off by default under a compiler cache (ccache does not cache compiles that use a PCH unless its
# sloppiness allows it, tn_pch_default in toolchain/cmake/TetranavCommon.cmake): -DTETRANAV_TEST_PCH=ON|OFF.
option(TETRANAV_TEST_PCH "Precompiled header (GoogleTest, Eigen, std) for the test executables" ${tn_pch_default})
# Extra compile options for the test sources only (not the libraries, tools and tetranav-sim they test; they keep
# the preset's flags). CMakePresets.json: the host preset compiles the test sources at -O1 (about 12 % less
# compile time than its -O2); host-asan compiles them without UBSan's `null` and `alignment` checks (a third
# less compile time: these two instrument every reference an Eigen expression binds). The code under test
# keeps every check; a null dereference in a test source is still caught, by ASan (SEGV with a stack trace).
# docs/performance.md, "The test command's time: where it goes".
set(TETRANAV_TEST_COMPILE_OPTIONS "" CACHE STRING "Compile options appended for the test sources only (e.g. -O1)")
set(tn_test_definitions
    TETRANAV_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
    TETRANAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    TETRANAV_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
if(TETRANAV_TEST_PCH)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/tn_test_pch.cpp
       CONTENT "// The donor of the tests' precompiled header.\n")
  add_library(tn_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/tn_test_pch.cpp)
  target_link_libraries(tn_test_pch PRIVATE tn_common GTest::gtest GTest::gmock tn_test_warnings)
  target_compile_definitions(tn_test_pch PRIVATE ${tn_test_definitions})
  target_compile_options(tn_test_pch PRIVATE ${TETRANAV_TEST_COMPILE_OPTIONS})
  target_precompile_headers(tn_test_pch PRIVATE
    <gtest/gtest.h> <Eigen/Dense> <algorithm> <array> <cmath> <cstdint> <cstdio> <cstdlib> <cstring> <fstream>
    <limits> <map> <memory> <random> <sstream> <string> <vector>)
endif()

function(tn_add_test_dir dir)
  file(GLOB_RECURSE tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  file(GLOB_RECURSE helpers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/support_*.cpp)
  foreach(src ${tests})
    # tests/math/ins/test_filter.cpp -> test_math_ins_filter (the folders below tests/ mirror the source tree).
    file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${src})
    get_filename_component(sub ${rel} DIRECTORY)
    get_filename_component(stem ${src} NAME_WE)
    string(REGEX REPLACE "^test_" "" stem ${stem})
    # The folder's name is not repeated: tests/drivers/h48c/test_h48c_spi.cpp -> test_drivers_h48c_spi.
    get_filename_component(last ${sub} NAME)
    string(REPLACE "/" "_" sub ${sub})
    if(stem STREQUAL last)
      set(exe test_${sub})
    else()
      string(REGEX REPLACE "^${last}_" "" stem ${stem})
      set(exe test_${sub}_${stem})
    endif()
    add_executable(${exe} ${src} ${helpers})
    target_link_libraries(${exe} PRIVATE ${TETRANAV_TEST_LIBS_${dir}} tn_test_root ${GEOGRAPHICLIB_LIBRARY}
                          GTest::gtest_main GTest::gmock tn_test_warnings)
    target_include_directories(${exe} SYSTEM PRIVATE ${GEOGRAPHICLIB_INCLUDE_DIR})
    target_compile_definitions(${exe} PRIVATE ${tn_test_definitions})
    target_compile_options(${exe} PRIVATE ${TETRANAV_TEST_COMPILE_OPTIONS})
    if(TETRANAV_TEST_PCH)
      target_precompile_headers(${exe} REUSE_FROM tn_test_pch)
    endif()
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
    gtest_discover_tests(${exe} TEST_PREFIX "${dir}." DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()

foreach(dir math calib drivers firmware host_sim)
  tn_add_test_dir(${dir})
endforeach()
# GoogleTest cases labelled `once` (host preset only, toolchain/test_all.sh): each starts one tnav process per
# point, a hundred or more times, through the same code as a short case of its suite that host-asan keeps
# (TnavWmm.WarningsAreReported: both models, every output field), so under the sanitizers they cost half a
# minute each and find nothing the short case does not. The labels are set when ctest has loaded the discovered
# cases (this include file comes after theirs). ctest ignores a name it does not know: rename a case here too.
set(tn_once_gtests
    host_sim.TnavWmm.AgreesWithGeographicLibAtRandomPointsAndDates
    host_sim.TnavWmm.ReproducesTheOfficialTable)
list(JOIN tn_once_gtests " " tn_once_list)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/tn_once_gtests.cmake
     CONTENT "set_tests_properties(${tn_once_list} PROPERTIES LABELS once)\n")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/tn_once_gtests.cmake)
# The array-aiding study forward-models the H48C and LISY300 readings with the drivers' own conversions.
target_link_libraries(test_math_ins_array_aiding PRIVATE tn_drivers)
# The gyro temperature study runs the unit's estimator tuning (header-only: firmware/app/nav/unit_ins_params.hpp).
target_link_libraries(test_math_ins_gyro_temp PRIVATE tn_app_unit_ins_params)
# The air-data build against the 16-state build, both with the unit's tuning.
target_link_libraries(test_math_ins_air_build PRIVATE tn_app_unit_ins_params)
# The same study's full table for docs/estimator.md: a report command, not a test (tests/math/ins/report_ins_gyro_temp.cpp).
# No test runs it: the sanitizer preset does not build it (TETRANAV_REPORTS=OFF).
option(TETRANAV_REPORTS "Build the report commands (tests/*/report_*.cpp)" ON)
if(TETRANAV_REPORTS)
  add_executable(report_ins_gyro_temp math/ins/report_ins_gyro_temp.cpp)
  target_link_libraries(report_ins_gyro_temp PRIVATE tn_math tn_ins tn_app_unit_ins_params tn_test_root
                        ${GEOGRAPHICLIB_LIBRARY} tn_test_warnings)
  target_include_directories(report_ins_gyro_temp SYSTEM PRIVATE ${GEOGRAPHICLIB_INCLUDE_DIR})
  set_target_properties(report_ins_gyro_temp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
endif()

# Host benchmarks (Google Benchmark): tests/bench/bench_*.cpp -> build/<preset>/bin/tetranav-host-bench (the QEMU
# image of firmware/bench/ is tetranav-bench.elf).
option(TETRANAV_BENCHMARKS "Build host benchmarks" ON)
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/bench_*.cpp)
if(TETRANAV_BENCHMARKS AND bench_srcs)
  find_package(benchmark REQUIRED)
  add_executable(tetranav-host-bench ${bench_srcs})
  target_link_libraries(tetranav-host-bench PRIVATE ${TETRANAV_TEST_LIBS_bench} tn_test_root benchmark::benchmark_main
                        tn_test_warnings)
endif()

# Further test registrations (QEMU boot test, tool end-to-end tests, clients) live in tests/<dir>/CMakeLists.txt.
# The long ones (QEMU runs, fuzz runs, real clients, the browser, the MIMU4444 decodes) carry a COST of about their
# seconds: in a fresh build tree (no Testing/Temporary/CTestCostData.txt yet, as in CI) ctest -j2 then starts them
# first instead of last (they are registered after the GoogleTest cases), so the run does not end on one core.
foreach(dir math calib drivers firmware host_sim clients toolchain)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
