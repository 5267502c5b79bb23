#!/usr/bin/env bash
# Builds the settings-record libFuzzer target (tests/fuzz/fuzz_settings.cpp: the RecordStore's two slots and the
# calibration record decoder) with clang (-fsanitize=fuzzer,address,undefined; target code, so no exceptions or
# RTTI) and runs it for a bounded time, seeded with a valid record (identity calibration) in every header mode.
# Usage: run_fuzz_settings.sh SOURCE_DIR WORK_DIR [SECONDS]
# Exit: 0 clean run, 77 clang/libFuzzer not available (ctest SKIP), anything else a crash or build failure.
set -euo pipefail
src=${1:?source dir}
work=${2:?work dir}
secs=${3:-10}
cxx=${TETRANAV_FUZZ_CXX:-$(command -v clang++ || command -v clang++-14 || true)}
if [[ -z "$cxx" ]]; then
  echo "run_fuzz_settings.sh: clang++ not found; skipping" >&2
  exit 77
fi
mkdir -p "$work/corpus" "$work/artifacts"
if ! "$cxx" -std=c++17 -O1 -g -fno-exceptions -fno-rtti -fsanitize=fuzzer,address,undefined \
     -fno-sanitize-recover=undefined -DEIGEN_NO_MALLOC -I"$src" -isystem /usr/include/eigen3 \
     "$src/tests/fuzz/fuzz_settings.cpp" "$src/firmware/app/record_store.cpp" \
     "$src/firmware/app/calibration/calibration_record.cpp" "$src/drivers/recording/crc32.cpp" \
     -o "$work/fuzz_settings" 2> "$work/build.log"; then
  if grep -qE "libclang_rt.fuzzer|unsupported option '-fsanitize=fuzzer" "$work/build.log"; then
    echo "run_fuzz_settings.sh: libFuzzer runtime missing (libclang-rt-dev); skipping" >&2
    exit 77
  fi
  cat "$work/build.log" >&2
  exit 1
fi
# Seeds: the record of an identity calibration (calibration_set.hpp's layout: "TNCA", version 1, 6 slots, then
# per slot 19 little-endian floats and poses/parameters/pad), twice (slots A and B), under each header mode, and
# one with a settings tail.
python3 - "$work/corpus" <<'PY'
import struct, sys
out = sys.argv[1]
rec = struct.pack('<IHBBI', 0x41434E54, 1, 6, 0, 0x3F)
for s in range(6):
    rec += struct.pack('<9f', 1, 0, 0, 0, 1, 0, 0, 0, 1) + struct.pack('<3f3fffff', 0.1, -0.2, 0.3, 0, 0, 0, 0, 25, 0, 0.01)
    rec += struct.pack('<HBB', 96, 9, 0)
for mode in range(8):
    open(f'{out}/record_mode{mode}', 'wb').write(bytes([mode]) + rec + rec)
open(f'{out}/record_tail', 'wb').write(bytes([3]) + rec + b'OUTPUT NMEA' + rec + b'OUTPUT MAVLINK')
PY
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$work/fuzz_settings" -max_total_time="$secs" -max_len=8200 -timeout=10 -rss_limit_mb=1024 -error_exitcode=1 \
  -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$work/corpus" 2>&1 | tail -n 25
exit "${PIPESTATUS[0]}"
