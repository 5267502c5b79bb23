#!/bin/sh
# Long run of the seven libFuzzer targets (tests/fuzz/: NMEA, console, CSV, panel, settings record, DataFlash,
# ULog), each built with clang (-fsanitize=fuzzer,address,undefined) and run for SECONDS (default 120) on its
# seeds. ctest runs each for 5 s only (label `once`, host preset; -DTETRANAV_<NAME>_FUZZ_SECONDS= to change), so
# this is where the fuzzers search long: run it after a change to a parser (docs/performance.md, "The test
# command's time: where it goes"). Not part of ./toolchain/test_all.sh (about 15 minutes at the default).
# Exit: 0 every run clean, 77 clang or its libFuzzer runtime missing, else the first failing run's status.
# Usage: toolchain/fuzz_long_run.sh [SECONDS] [WORK_DIR]
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
secs=${1:-120}
work=${2:-$here/build/fuzz_long_run}
for name in nmea console csv panel settings dataflash ulog; do
  script=$here/tests/fuzz/run_fuzz_$name.sh
  [ "$name" = nmea ] && script=$here/tests/fuzz/run_fuzz.sh
  echo "fuzz_long_run: $name, $secs s"
  bash "$script" "$here" "$work/$name" "$secs"
done
echo "fuzz_long_run: all seven runs clean"
