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
source "$src/tests/fuzz/fuzz_common.sh"
fuzz_build fuzz_settings -fno-exceptions -fno-rtti -DEIGEN_NO_MALLOC -isystem /usr/include/eigen3 -- \
  "$src/tests/fuzz/fuzz_settings.cpp" "$src/firmware/app/record_store.cpp" \
  "$src/firmware/app/calibration/calibration_record.cpp" "$src/drivers/recording/crc32.cpp"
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
fuzz_run fuzz_settings 8200
