#!/bin/sh
# Long run of the QEMU replay image (docs/performance.md, "Long run"): a 600 s synthetic drive (tnav log synth
# --duration-s 600: 30 s still, then 570 s of acceleration, cruise, climb and turn) through
# build/qemu/bin/tetranav-replay.elf with STATUS at 60 s, 300 s, 590 s and at the end, so task times, misses and
# the stack high-water mark can be compared across the run. Not part of ctest (about 4 minutes at --shift 5).
# Usage: toolchain/qemu_long_run.sh [OUT_DIR] [--shift N]
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-$here/build/long_run}
icount=${3:-5}
mkdir -p "$out"
"$here/build/host/bin/tnav" log synth "$out/drive600.tnr" --duration-s 600
printf '60 STATUS\n300 STATUS\n590 STATUS\nend STATUS\n' > "$out/script.txt"
"$here/toolchain/qemu_replay.sh" "$out/drive600.tnr" "$out/target.csv" --shift "$icount" \
  --script "$out/script.txt" --console "$out/console.txt" | tee "$out/summary.txt"
grep -E '^(uptime_us|accel_gyro|array_decoder|mechanization|magnetometer|gps|air_data|console|cal_optimizer|stack_used)' \
  "$out/console.txt"
