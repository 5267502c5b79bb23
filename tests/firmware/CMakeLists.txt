# QEMU boot test: needs build/qemu/bin/tetranav.elf (toolchain/test_all.sh builds the qemu preset first).
# A missing image FAILS the test (it is not skipped).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
find_program(TETRANAV_QEMU qemu-system-arm)
set(TETRANAV_QEMU_ELF ${CMAKE_SOURCE_DIR}/build/qemu/bin/tetranav.elf CACHE FILEPATH "QEMU image for the boot test")
add_test(NAME firmware.qemu_boot
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/toolchain/qemu_console.py
                 --qemu ${TETRANAV_QEMU} --elf ${TETRANAV_QEMU_ELF} --version ${PROJECT_VERSION})
set_tests_properties(firmware.qemu_boot PROPERTIES TIMEOUT 300 LABELS once ENVIRONMENT "ASAN_OPTIONS=;UBSAN_OPTIONS=")
