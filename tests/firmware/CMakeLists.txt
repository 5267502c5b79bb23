# QEMU boot test: needs build/qemu/bin/tetranav.elf (toolchain/test_all.sh builds the qemu preset first).
# A missing image FAILS the test (it is not skipped).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(TETRANAV_QEMU qemu-system-arm)
set(TETRANAV_QEMU_ELF ${CMAKE_SOURCE_DIR}/build/qemu/bin/tetranav.elf CACHE FILEPATH "QEMU image for the boot test")
add_test(NAME firmware.qemu_boot
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/qemu_console.py
                 --qemu ${TETRANAV_QEMU} --elf ${TETRANAV_QEMU_ELF} --version ${PROJECT_VERSION})
set_tests_properties(firmware.qemu_boot PROPERTIES TIMEOUT 300 LABELS once ENVIRONMENT "ASAN_OPTIONS=;UBSAN_OPTIONS=")

# Bounded libFuzzer run of the console line editor (tests/fuzz/fuzz_console.cpp); skipped (77) without clang.
set(TETRANAV_CONSOLE_FUZZ_SECONDS 15 CACHE STRING "Duration of the bounded console fuzz run in ctest (s)")
add_test(NAME firmware.console_fuzz
         COMMAND bash ${CMAKE_SOURCE_DIR}/tests/fuzz/run_fuzz_console.sh ${CMAKE_SOURCE_DIR}
                 ${CMAKE_BINARY_DIR}/fuzz_console ${TETRANAV_CONSOLE_FUZZ_SECONDS})
set_tests_properties(firmware.console_fuzz PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 LABELS once)

# Host/target agreement: the demo drive and a drive with injected faults through tetranav-sim and through the
# QEMU replay image (toolchain/qemu_agreement.sh; about 20 s each). A missing image FAILS the test.
set(TETRANAV_QEMU_REPLAY_ELF ${CMAKE_SOURCE_DIR}/build/qemu/bin/tetranav-replay.elf CACHE FILEPATH
    "QEMU replay image for the agreement tests")
foreach(kind demo faults)
  add_test(NAME firmware.qemu_agreement_${kind}
           COMMAND sh ${CMAKE_SOURCE_DIR}/toolchain/qemu_agreement.sh ${kind} ${CMAKE_BINARY_DIR}/bin
                   ${TETRANAV_QEMU_REPLAY_ELF})
  set_tests_properties(firmware.qemu_agreement_${kind} PROPERTIES TIMEOUT 600 LABELS once
                       ENVIRONMENT "ASAN_OPTIONS=;UBSAN_OPTIONS=")
endforeach()
