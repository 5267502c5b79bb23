#!/bin/sh
# Everything CI checks (.ci/run calls this): toolchain set-up, the four presets (qemu first: the host tests
# boot build/qemu/bin/tetranav.elf), then every host test in the host and host-asan builds, QEMU test included.
# 2 cores: -j2 everywhere.
set -eu
cd "$(dirname "$0")/.."
if [ "$(id -u)" -eq 0 ]; then sh toolchain/setup.sh; else sudo sh toolchain/setup.sh; fi
# The include graph against docs/architecture.md's dependency rules first: it needs no build (also a ctest).
python3 toolchain/check_layering.py
# Every C++ file against .clang-format (Debian's clang-format 14; also a ctest, toolchain.format): no build needed.
python3 toolchain/check_format.py
for p in qemu stm32f405 host host-asan; do
  cmake --preset "$p" >/dev/null
  cmake --build --preset "$p" -j2
done
# The board-size limits: flash <= 90 % of 256 KB (235,930 B), static main SRAM <= 64 KB, >= 10 KB CCM free;
# then that no -Os file of the board images can hand its copy of a template to the -O2 (200 Hz) code.
python3 toolchain/check_board_size.py build/stm32f405/bin/tetranav.elf
python3 toolchain/check_size_optimized.py build/stm32f405
python3 toolchain/check_size_optimized.py build/qemu
ctest --preset host -j2
# Tests labelled `once` (the QEMU runs of the ARM image, the clang libFuzzer runs, the tests that drive real
# external clients: gpsd, node, chromium, and the GoogleTest cases of tests/CMakeLists.txt's tn_once_gtests) test
# code that the sanitizer build does not compile, or cost more than they find twice: they run once, in the host
# preset above. The fuzzers run 5 s each here; toolchain/fuzz_long_run.sh runs them long (not part of this).
# The host-asan build runs the host preset's tnav (TETRANAV_TNAV_FROM in CMakePresets.json): the test
# executables, libraries and tetranav-sim are sanitized; the sanitized tnav is toolchain/test_asan_tnav.sh's.
ctest --preset host-asan -j2 -LE '^once$'
echo "test_all: all presets built, all host and host-asan tests passed"
