#!/bin/sh
# Replays a recording on the real ARM image under QEMU (netduinoplus2): build/qemu/bin/tetranav-replay.elf
# reads REC.tnr through semihosting, runs the whole application at emulated real time and writes the same
# navigation CSV as `tetranav-sim --replay REC.tnr --out OUT.csv` (firmware/boards/stm32f405/replay_main.cpp).
# The console (USART1) goes to stdout, or to --console FILE; the run's counts line and "replay: ..." summary
# follow on stdout (semihosting).
#
# Usage: toolchain/qemu_replay.sh REC.tnr OUT.csv [--script FILE] [--shift N] [--console FILE] [--elf ELF]
#   --script FILE  console input: "T_S COMMAND", "end COMMAND" or "start COMMAND" (before the first sample, as a
#                  stored setting: "start AIR FUSION ON" gives the CSV its wind columns) lines (default: STATUS
#                  at the end)
#   --shift N      QEMU -icount shift=N: one instruction takes 2^N ns of emulated time (default 5: 31 MIPS,
#                  about 2.5 emulated seconds per host second; instruction counts in STATUS do not depend on N,
#                  TIM2 is prescaled by 2^N; see docs/performance.md)
# Exit status: the image's (0 ok, 1 bad recording / cannot write, 2 usage, 3 frames dropped), 124 on timeout.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
usage() { echo "usage: qemu_replay.sh REC.tnr OUT.csv [--script FILE] [--shift N] [--console FILE] [--elf ELF]" >&2; exit 2; }
[ $# -ge 2 ] || usage
rec=$1; out=$2; shift 2
script=""; icount=5; console=""; elf=$here/build/qemu/bin/tetranav-replay.elf; timeout_s=${QEMU_REPLAY_TIMEOUT_S:-1800}
while [ $# -gt 0 ]; do
  case $1 in
    --script) [ $# -ge 2 ] || usage; script=$2; shift 2 ;;
    --shift) [ $# -ge 2 ] || usage; icount=$2; shift 2 ;;
    --console) [ $# -ge 2 ] || usage; console=$2; shift 2 ;;
    --elf) [ $# -ge 2 ] || usage; elf=$2; shift 2 ;;
    *) usage ;;
  esac
done
case $icount in ''|*[!0-9]*) echo "qemu_replay: error: --shift must be 0..10" >&2; exit 2 ;; esac
[ "$icount" -le 10 ] || { echo "qemu_replay: error: --shift must be 0..10" >&2; exit 2; }
[ -f "$elf" ] || { echo "qemu_replay: error: $elf missing (cmake --preset qemu && cmake --build --preset qemu -j2)" >&2; exit 2; }
[ -f "$rec" ] || { echo "qemu_replay: error: no recording $rec" >&2; exit 2; }
[ -z "$script" ] || [ -f "$script" ] || { echo "qemu_replay: error: no script $script" >&2; exit 2; }

# Semihosting names are relative to QEMU's working directory: a scratch directory with plain names (no
# spaces or commas to quote in -semihosting-config).
work=$(mktemp -d "${TMPDIR:-/tmp}/qemu_replay.XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM
ln -s "$(cd "$(dirname "$rec")" && pwd)/$(basename "$rec")" "$work/rec.tnr"
args="arg=tetranav-replay,arg=rec.tnr,arg=out.csv,arg=$icount"
if [ -n "$script" ]; then
  ln -s "$(cd "$(dirname "$script")" && pwd)/$(basename "$script")" "$work/script.txt"
  args="$args,arg=script.txt"
fi
status=0
(cd "$work" && timeout "$timeout_s" qemu-system-arm -M netduinoplus2 -display none -monitor none \
  -serial file:console.txt -icount shift="$icount" -chardev file,id=semihost,path=semihost.txt \
  -semihosting-config enable=on,target=native,chardev=semihost,"$args" -kernel "$elf" </dev/null) || status=$?
# (sed: a newline after the console's last line, so the semihosting lines start on their own)
if [ -n "$console" ]; then tr -d '\r' < "$work/console.txt" | sed -e '$a\' > "$console"
else tr -d '\r' < "$work/console.txt" | sed -e '$a\'; fi
cat "$work/semihost.txt"
if [ -f "$work/out.csv" ]; then cp "$work/out.csv" "$out"; fi
if [ "$status" -ne 0 ]; then echo "qemu_replay: error: the replay image exited with $status" >&2; fi
exit "$status"
