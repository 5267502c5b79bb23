# QEMU boot test: needs build/qemu/bin/tetranav.elf (toolchain/test_all.sh builds the qemu preset first).
# A missing image FAILS the test (it is not skipped).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(TETRANAV_QEMU qemu-system-arm)
set(TETRANAV_QEMU_ELF ${CMAKE_SOURCE_DIR}/build/qemu/bin/tetranav.elf CACHE FILEPATH "QEMU image for the boot test")
add_test(NAME firmware.qemu_boot
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/qemu_console.py
                 --qemu ${TETRANAV_QEMU} --elf ${TETRANAV_QEMU_ELF} --version ${PROJECT_VERSION})
set_tests_properties(firmware.qemu_boot PROPERTIES TIMEOUT 300 LABELS once COST 23
                     ENVIRONMENT "ASAN_OPTIONS=;UBSAN_OPTIONS=")

# Bounded libFuzzer run of the console line editor (tests/fuzz/fuzz_console.cpp); skipped (77) without clang.
# 5 s in ctest, like every fuzz run: toolchain/fuzz_long_run.sh runs the seven fuzzers long.
set(TETRANAV_CONSOLE_FUZZ_SECONDS 5 CACHE STRING "Duration of the bounded console fuzz run in ctest (s)")
add_test(NAME firmware.console_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz_console.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz_console ${TETRANAV_CONSOLE_FUZZ_SECONDS})
set_tests_properties(firmware.console_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once
                     COST ${TETRANAV_CONSOLE_FUZZ_SECONDS})

# Host/target agreement: the demo drive, a drive with injected faults and a windy circuit with the airspeed
# update on (its wind columns compared) through tetranav-sim and through the QEMU replay image
# (toolchain/qemu_agreement.sh; about 20 s each, the wind run 40-60 s). A missing image FAILS the test.
set(TETRANAV_QEMU_REPLAY_ELF ${CMAKE_SOURCE_DIR}/build/qemu/bin/tetranav-replay.elf CACHE FILEPATH
    "QEMU replay image for the agreement tests")
foreach(kind demo faults wind)
  add_test(NAME firmware.qemu_agreement_${kind}
           COMMAND sh ${CMAKE_SOURCE_DIR}/toolchain/qemu_agreement.sh ${kind} ${CMAKE_BINARY_DIR}/bin
                   ${TETRANAV_QEMU_REPLAY_ELF})
  set_tests_properties(firmware.qemu_agreement_${kind} PROPERTIES TIMEOUT 600 LABELS once COST 14
                       ENVIRONMENT "ASAN_OPTIONS=;UBSAN_OPTIONS=")
endforeach()
# The same agreement on a real flight: the first 110 s of the shared ArduCopter log re-encoded as the unit's
# recording (tnav log import --tnr; about 45 s). Skipped (77) without ../shared.
add_test(NAME firmware.qemu_agreement_flight
         COMMAND sh ${CMAKE_SOURCE_DIR}/toolchain/qemu_agreement.sh flight ${CMAKE_BINARY_DIR}/bin
                 ${TETRANAV_QEMU_REPLAY_ELF})
set_tests_properties(firmware.qemu_agreement_flight PROPERTIES TIMEOUT 600 LABELS once SKIP_RETURN_CODE 77
                     ENVIRONMENT "ASAN_OPTIONS=;UBSAN_OPTIONS=")

# The board-size limits on the board image (toolchain/check_board_size.py: flash <= 235,930 B, static main
# SRAM <= 64 KB, >= 10 KB of CCM free; arm-none-eabi-size -A). toolchain/test_all.sh also runs it right after
# the builds; here it is skipped (77) when build/stm32f405 has not been built. The second test is the check's
# own: the QEMU image (no CCM, everything in the main SRAM, ~100 KB) must be reported over the limit.
set(TETRANAV_BOARD_ELF ${CMAKE_SOURCE_DIR}/build/stm32f405/bin/tetranav.elf CACHE FILEPATH
    "Board image for the size check")
add_test(NAME firmware.board_size
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/check_board_size.py ${TETRANAV_BOARD_ELF}
                 --skip-missing)
set_tests_properties(firmware.board_size PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77 LABELS once)
add_test(NAME firmware.board_size_check_sees_an_over_limit_image
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/check_board_size.py ${TETRANAV_QEMU_ELF}
                 --expect-over)
set_tests_properties(firmware.board_size_check_sees_an_over_limit_image PROPERTIES TIMEOUT 60 LABELS once)

# No -Os object of the board images (tn_size_optimized: code off the 200 Hz path) may define a weak symbol that
# an -O2 object defines too, or the linker could give the 200 Hz code the copy compiled for size
# (toolchain/check_size_optimized.py); skipped (77) when the preset has not been configured.
foreach(preset stm32f405 qemu)
  add_test(NAME firmware.size_optimized_${preset}
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/check_size_optimized.py
                   ${CMAKE_SOURCE_DIR}/build/${preset} --skip-missing)
  set_tests_properties(firmware.size_optimized_${preset} PROPERTIES TIMEOUT 60 SKIP_RETURN_CODE 77 LABELS once)
endforeach()
