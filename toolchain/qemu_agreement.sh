#!/bin/sh
# Host/target agreement (ctest firmware.qemu_agreement_*): one recording through tetranav-sim and through the
# QEMU image tetranav-replay.elf, then toolchain/compare_replays.py (same alignment sample, position within
# 0.05 m, attitude within 0.05 deg, identical flags and counts). docs/performance.md, "Host/target agreement".
# Usage: toolchain/qemu_agreement.sh demo|faults BUILD_HOST_BIN QEMU_ELF
#   demo    60 s synthetic drive (tnav log synth --duration-s 60: 30 s still, then the acceleration and turn)
#   faults  the same drive with a 100 m GPS jump (40-43 s), a 0.2 s IMU dropout (45 s), a magnetic disturbance
#           of (5000, -3000, 2000) nT (48-52 s) and a 5 s GPS outage (52-57 s): tnav faults
#   wind    a 100 s windy circuit (tnav log synth --wind-ned-mps 3 -2 --pitot-scale 1.04: the generator of
#           host_sim.ReplayWind) with the airspeed update on (AIR FUSION ON SCALE: stored in tetranav-sim
#           --settings, a "start" line of the QEMU script): the CSVs carry the wind columns, compared within
#           0.05 m/s (compare_replays.py --wind-tol-mps)
#   flight  the first 110 s of the shared ArduCopter flight (../shared/data/flight/log171/log171.bin: alignment on
#           the ground, GPS, take-off at 74 s), re-encoded by tnav log import --tnr; exit 77 (skip) without it.
#           TETRANAV_FLIGHT_LOG=FILE and TETRANAV_FLIGHT_S=S choose another log and length.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
[ $# -eq 3 ] || { echo "usage: qemu_agreement.sh demo|faults|wind|flight BUILD_HOST_BIN QEMU_ELF" >&2; exit 2; }
kind=$1; bin=$2; elf=$3
[ -f "$elf" ] || { echo "qemu_agreement: error: $elf missing (build the qemu preset first)" >&2; exit 1; }
flight_log=${TETRANAV_FLIGHT_LOG:-$here/../shared/data/flight/log171/log171.bin}
if [ "$kind" = flight ] && [ ! -f "$flight_log" ]; then
  echo "qemu_agreement: skipped: no $flight_log (needs ../shared)"
  exit 77
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/qemu_agreement.XXXXXX")
trap 'rm -rf "$work"' EXIT INT TERM
sim_settings=""
qemu_script=""
if [ "$kind" = flight ]; then
  "$bin/tnav" log import "$flight_log" --tnr "$work/drive.tnr" --duration-s "${TETRANAV_FLIGHT_S:-110}"
elif [ "$kind" = wind ]; then
  "$bin/tnav" log synth "$work/drive.tnr" --duration-s 100 --seed 11 --wind-ned-mps 3 -2 --pitot-scale 1.04
  printf 'AIR FUSION ON SCALE\n' | "$bin/tetranav-sim" --replay "$work/drive.tnr" --settings "$work/unit.bin" \
    --duration-s 2 > /dev/null
  sim_settings="--settings $work/unit.bin"
  printf 'start AIR FUSION ON SCALE\nend STATUS\n' > "$work/script.txt"
  qemu_script="--script $work/script.txt"
else
  "$bin/tnav" log synth "$work/drive.tnr" --duration-s 60
fi
rec=$work/drive.tnr
case $kind in
  demo|flight|wind) ;;
  faults)
    "$bin/tnav" faults "$work/drive.tnr" "$work/faults.tnr" --gps-jump 40,3,100 --imu-dropout 45,0.2 \
      --mag-disturbance 48,4,5000,-3000,2000 --gps-outage 52,5
    rec=$work/faults.tnr ;;
  *) echo "qemu_agreement: error: unknown recording '$kind'" >&2; exit 2 ;;
esac
# shellcheck disable=SC2086 # $sim_settings and $qemu_script are empty or one option with its (space-free) path
"$bin/tetranav-sim" --replay "$rec" $sim_settings --out "$work/host.csv" </dev/null > "$work/host.txt"
# shellcheck disable=SC2086
"$here/toolchain/qemu_replay.sh" "$rec" "$work/target.csv" --elf "$elf" --console "$work/console.txt" \
  $qemu_script > "$work/target.txt"
host_counts=$(grep '^counts:' "$work/host.txt")
target_counts=$(grep '^counts:' "$work/target.txt")
grep '^replay:' "$work/target.txt"
python3 "$here/toolchain/compare_replays.py" "$work/host.csv" "$work/target.csv" \
  --counts "$host_counts" "$target_counts"
# The wind run must have fused airspeed on both sides (compare_replays.py has checked the counts are equal)
# and carry the wind columns.
if [ "$kind" = wind ]; then
  head -1 "$work/target.csv" | grep -q ',wind_n_mps,wind_e_mps,' ||
    { echo "qemu_agreement: error: the QEMU CSV has no wind columns" >&2; exit 1; }
  n=$(printf '%s\n' "$target_counts" | sed -n 's/.* airspeed_used=\([0-9]*\).*/\1/p')
  [ -n "$n" ] && [ "$n" -gt 100 ] || { echo "qemu_agreement: error: airspeed not fused: $target_counts" >&2; exit 1; }
  echo "airspeed_used=$n on both sides, wind columns compared"
fi
# The faults recording must exercise the estimator's gates: the 100 m jump's fixes rejected on both sides
# (compare_replays.py has checked that every accepted/rejected count is equal).
if [ "$kind" = faults ]; then
  for c in "$host_counts" "$target_counts"; do
    n=$(printf '%s\n' "$c" | sed -n 's/.* gnss_pos_rejected=\([0-9]*\).*/\1/p')
    [ -n "$n" ] && [ "$n" -gt 0 ] || { echo "qemu_agreement: error: no GPS fix rejected in the faults run: $c" >&2; exit 1; }
  done
  echo "gnss_pos_rejected > 0 on both sides"
fi
