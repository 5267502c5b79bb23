#!/bin/bash
# CPU time of `tnav ins` (the whole process, start included) on every shared set, as IMU samples per
# CPU-second: perf stat's task-clock (user + sys, the figure /usr/bin/time gives, at a finer resolution),
# the mean of 5 runs. The outputs stay in OUTDIR, so two builds can be compared byte for byte
# (`cmp OUT_A/X.nav OUT_B/X.nav`). docs/performance.md, "tnav ins on every shared set".
#   usage: toolchain/bench_tnav_ins.sh path/to/tnav OUTDIR [SHARED_DATA_DIR]
set -u
T=$(readlink -f "$1")
O=$2
S=$(readlink -f "${3:-$(dirname "$0")/../../shared/data}")
mkdir -p "$O" && cd "$O" || exit 1
command -v perf > /dev/null || { echo "bench_tnav_ins: needs perf (linux-perf)" >&2; exit 1; }
run() {
  local name=$1 n=$2
  shift 2
  perf stat -x, -e task-clock -r 5 -o "$name.perf" "$T" "$@" > "$name.stdout" 2> "$name.stderr" || {
    echo "$name: tnav failed (see $O/$name.stderr)" >&2
    return
  }
  local ms
  ms=$(grep task-clock "$name.perf" | cut -d, -f1)
  # "-": the IMU samples the run used, from its --json output (a flight log's chosen IMU).
  [ "$n" = - ] && n=$(grep -m1 -o '"samples": [0-9]*' "$name.stdout" | cut -d' ' -f2)
  awk -v n="$name" -v s="$n" -v ms="$ms" 'BEGIN { printf "%-16s %7d samples %8.1f CPU-ms %8.0f samples/CPU-s\n", n, s, ms, s / ms * 1000 }'
}
D=$S/ins/navego-synth-adis16405
F="--imu-rate-hz 200 --arw-deg-rt-h 2 --vrw-mps-rt-h 0.2 --gyro-bias-std-deg-h 25.2 --accel-bias-std-mgal 196.133
   --bias-corr-time-s 100 --gyro-bias-init-deg-h 10800,10800,10800 --gyro-bias-init-std-deg-h 623.5
   --accel-bias-init-mps2 0.4903325,0.4903325,0.4903325 --accel-bias-init-std-mgal 2831
   --init-lla-deg-m -32.830773999564556,-68.7927820001382,700.0000000009271
   --init-vel-ned-mps 0.019318516525781367,-0.005176380902050415,0 --init-att-deg 0,0,-15"
# shellcheck disable=SC2086
run navego_full "$(wc -l < "$D/imu.txt")" ins --imu "$D/imu.txt" --gnss "$D/gnss.txt" --out navego_full.nav $F --json
# shellcheck disable=SC2086
run navego_outage "$(wc -l < "$D/imu.txt")" ins --imu "$D/imu.txt" --gnss "$D/gnss_outage.txt" --out navego_outage.nav $F --json
L=$S/flight/log171
run log171 "$(wc -l < "$L/imu.txt")" ins --imu "$L/imu.txt" --gnss "$L/gnss.txt" --baro "$L/baro.txt" --out log171.nav --json
run log171_mag "$(wc -l < "$L/imu.txt")" ins --imu "$L/imu.txt" --gnss "$L/gnss.txt" --baro "$L/baro.txt" --mag "$L/mag.txt" --out log171_mag.nav --json
run log171_bin - ins --log "$L/log171.bin" --out log171_bin.nav --json
# The PX4 ULogs in one step (sample.ulg and sample_appended_multiple.ulg hold no GNSS fix: --log refuses them).
for f in "$S"/flight/ulog/*.ulg; do
  run "ulog_$(basename "$f" .ulg)" - ins --log "$f" --out "ulog_$(basename "$f" .ulg).nav" --json
done
A=$S/flight/autoflpy
run autoflpy "$(wc -l < "$A/imu.txt")" ins --imu "$A/imu.txt" --gnss "$A/gnss_outage.txt" --baro "$A/baro.txt" --out autoflpy.nav --json
run autoflpy_air "$(wc -l < "$A/imu.txt")" ins --imu "$A/imu.txt" --gnss "$A/gnss_outage.txt" --baro "$A/baro.txt" --airspeed "$A/airspeed.txt" --sideslip --imu-rate-hz 50 --out autoflpy_air.nav --json
for f in "$S"/imu/broad/*.csv; do
  b=$(basename "$f" .csv)
  run "broad_${b:0:2}" $(($(wc -l < "$f") - 1)) ins --imu "$f" --imu-format broad --out "broad_${b:0:2}.nav" --json
done
[ -f synth.tnr ] || "$T" log synth synth.tnr --duration-s 300 --seed 5 --truth synth_truth.csv > /dev/null
run tnr "$(grep -c . synth_truth.csv)" ins --imu synth.tnr --out tnr.nav --json
