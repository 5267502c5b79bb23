cmake_minimum_required(VERSION 3.25)

# TETRANAV_PLATFORM selects what is built:
#   host      - pure libraries, host_sim (tetranav-sim, tnav), tests and benchmarks
#   stm32f405 - the board image (tetranav.elf/.bin/.hex) for a real STM32F405
#   qemu      - the same application for QEMU's netduinoplus2 machine (no CCM, stubbed clocks)
set(TETRANAV_PLATFORM "host" CACHE STRING "host | stm32f405 | qemu")
set_property(CACHE TETRANAV_PLATFORM PROPERTY STRINGS host stm32f405 qemu)

project(tetranav VERSION 0.1.0 LANGUAGES C CXX ASM)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_SOURCE_DIR}/toolchain/cmake)
include(TetranavCommon)

add_subdirectory(math)
add_subdirectory(calib)
add_subdirectory(drivers)
add_subdirectory(firmware)

if(TETRANAV_PLATFORM STREQUAL "host")
  add_subdirectory(host_sim)
  tn_reuse_lib_pch(tn_math tn_ins tn_calib tn_drivers tn_app tn_host_models tn_host_sim tn_flightlog tn_tnav_broad
                   tetranav-sim tnav)
  enable_testing()
  add_subdirectory(tests)
endif()
