#!/usr/bin/env bash
# Builds the NMEA libFuzzer target with clang (-fsanitize=fuzzer,address,undefined) and runs it for a bounded time,
# seeded with the gpsd captures. Usage: run_fuzz.sh SOURCE_DIR WORK_DIR [SECONDS]
# Exit: 0 clean run, 77 clang/libFuzzer not available (ctest SKIP), anything else a crash or build failure.
set -euo pipefail
src=${1:?source dir}
work=${2:?work dir}
secs=${3:-25}
cxx=${TETRANAV_FUZZ_CXX:-$(command -v clang++ || command -v clang++-14 || true)}
if [[ -z "$cxx" ]]; then
  echo "run_fuzz.sh: clang++ not found; skipping" >&2
  exit 77
fi
mkdir -p "$work/corpus" "$work/artifacts"
flags=(-std=c++17 -O1 -g -fno-exceptions -fno-rtti -fsanitize=fuzzer,address,undefined
       -fno-sanitize-recover=undefined -I"$src")
if ! "$cxx" "${flags[@]}" "$src/tests/fuzz/fuzz_nmea.cpp" "$src/drivers/nmea/nmea.cpp" "$src/drivers/gps/gps.cpp" \
     -o "$work/fuzz_nmea" 2> "$work/build.log"; then
  if grep -qE "libclang_rt.fuzzer|unsupported option '-fsanitize=fuzzer" "$work/build.log"; then
    echo "run_fuzz.sh: libFuzzer runtime missing (libclang-rt-dev); skipping" >&2
    exit 77
  fi
  cat "$work/build.log" >&2
  exit 1
fi
# Seeds: every capture, cut into pieces of ~20 lines (libFuzzer mutates small inputs faster).
for f in "$src"/tests/data/nmea/*.log; do
  split -l 20 -d -a 3 "$f" "$work/corpus/$(basename "$f" .log)_"
done
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$work/fuzz_nmea" -max_total_time="$secs" -max_len=2048 -timeout=10 -rss_limit_mb=1024 -error_exitcode=1 \
  -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$work/corpus" 2>&1 | tail -n 25
exit "${PIPESTATUS[0]}"
