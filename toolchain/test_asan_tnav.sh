#!/bin/sh
# The sanitized tnav: the host-asan preset with tnav itself built under AddressSanitizer and
# UndefinedBehaviorSanitizer (the test command's host-asan build runs the host preset's tnav instead:
# TETRANAV_TNAV_FROM in CMakePresets.json), then every host-asan test (label `once` aside) against it.
# Separate from ./toolchain/test_all.sh to keep that within CI's time (docs/performance.md, "The test command's
# time"); about 25 minutes on 2 cores from scratch. Build tree: build/host-asan-tnav.
set -eu
cd "$(dirname "$0")/.."
cmake --preset host-asan -B build/host-asan-tnav -DTETRANAV_TNAV_FROM= >/dev/null
cmake --build build/host-asan-tnav -j2
UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 ASAN_OPTIONS=detect_leaks=1 \
  ctest --test-dir build/host-asan-tnav -j2 -LE '^once$' --output-on-failure --timeout 900
echo "test_asan_tnav: the sanitized tnav passed every host-asan test"
