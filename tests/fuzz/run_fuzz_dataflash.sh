#!/usr/bin/env bash
# Builds the DataFlash libFuzzer target (tests/fuzz/fuzz_dataflash.cpp: the ArduPilot .bin/.log reader of
# host_sim/flightlog/) with clang (-fsanitize=fuzzer,address,undefined; host code) and runs it for a bounded time,
# seeded with pieces of the log171 excerpt in tests/data/flight (its FMT block, runs of messages, a damaged copy)
# and a short text log. Usage: run_fuzz_dataflash.sh SOURCE_DIR WORK_DIR [SECONDS]
# Exit: 0 clean run, 77 clang/libFuzzer not available (ctest SKIP), anything else a crash or build failure.
set -euo pipefail
src=${1:?source dir}
work=${2:?work dir}
secs=${3:-20}
source "$src/tests/fuzz/fuzz_common.sh"
fuzz_build fuzz_dataflash -- "$src/tests/fuzz/fuzz_dataflash.cpp" "$src/host_sim/flightlog/dataflash_reader.cpp"
log="$src/tests/data/flight/log171_head.bin"
head -c 8192 "$log" > "$work/corpus/head_8k.bin"
tail -c 6000 "$log" > "$work/corpus/tail_6k.bin"
head -c 4096 "$log" | tr '\001' '\377' > "$work/corpus/damaged_fmt.bin"
{ head -c 7000 "$log"; head -c 300 /dev/urandom; tail -c 3000 "$log"; } > "$work/corpus/garbage.bin"
printf 'FMT, 128, 89, FMT, BBnNZ, Type,Length,Name,Format,Columns\nFMT, 131, 43, IMU, IffffffIIf, TimeMS,GyrX,GyrY,GyrZ,AccX,AccY,AccZ,ErrG,ErrA,Temp\nFMT, 200, 27, FMTU, QBNN, TimeUS,FmtType,UnitIds,MultIds\nIMU, 11460, 0.0001, -0.0001, 0, 0.1, 0.2, -9.8, 0, 0, 40.5\nFMTU, 1, 131, sEEEooo--O, C000000--0\nPARM, ARSPD_RATIO, 2.0\n' > "$work/corpus/text.log"
fuzz_run fuzz_dataflash 16384
