#!/usr/bin/env bash
# Builds the CSV libFuzzer target (tests/fuzz/fuzz_csv.cpp: the CSV readers of tnav, tnav ins's row parser and
# its --config JSON) with clang (-fsanitize=fuzzer,address,undefined; host code, so exceptions on) and runs it for
# a bounded time, seeded with the repository's CSV files and a recording CSV, a config and rows written here. Usage: run_fuzz_csv.sh SOURCE_DIR WORK_DIR [SECONDS]
# Exit: 0 clean run, 77 clang/libFuzzer not available (ctest SKIP), anything else a crash or build failure.
set -euo pipefail
src=${1:?source dir}
work=${2:?work dir}
secs=${3:-20}
cxx=${TETRANAV_FUZZ_CXX:-$(command -v clang++ || command -v clang++-14 || true)}
if [[ -z "$cxx" ]]; then
  echo "run_fuzz_csv.sh: clang++ not found; skipping" >&2
  exit 77
fi
mkdir -p "$work/corpus" "$work/artifacts"
flags=(-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -I"$src" -isystem /usr/include/eigen3)
if ! "$cxx" "${flags[@]}" "$src/tests/fuzz/fuzz_csv.cpp" "$src/host_sim/recording_io.cpp" \
     "$src/drivers/recording/format.cpp" "$src/drivers/recording/crc32.cpp" -o "$work/fuzz_csv" 2> "$work/build.log"; then
  if grep -qE "libclang_rt.fuzzer|unsupported option '-fsanitize=fuzzer" "$work/build.log"; then
    echo "run_fuzz_csv.sh: libFuzzer runtime missing (libclang-rt-dev); skipping" >&2
    exit 77
  fi
  cat "$work/build.log" >&2
  exit 1
fi
# Seeds: the CSV files in tests/data cut into pieces of ~20 lines, and a small recording CSV of every frame type.
while IFS= read -r -d '' f; do
  split -l 20 -d -a 3 "$f" "$work/corpus/$(basename "$f" .csv)_"
done < <(find "$src/tests/data" -name '*.csv' -print0)
cat > "$work/corpus/recording.csv" <<'CSV'
# tetranav recording, format version 1
# sensor_set=255
# array_sensor_count=4
# array_cube_side_m=0.100000001
# accel_rate_hz=200
# description=seed
t_s,sensor,a1x_mps2,a1y_mps2,a1z_mps2,a2x_mps2,a2y_mps2,a2z_mps2,a3x_mps2,a3y_mps2,a3z_mps2,a4x_mps2,a4y_mps2,a4z_mps2,g1_radps,g2_radps,g3_radps,ax_mps2,ay_mps2,az_mps2,mx_nt,my_nt,mz_nt,static_pa,diff_pa,static_temp_c,air_temp_c,rh_pct,imu_temp_c,text
0.000000,accel_array,0.1,0.2,-9.8,0,0,-9.8,1e-3,0,-9.81,0,0,-9.8,,,,,,,,,,,,,,,,
0.000000,gyro,,,,,,,,,,,,,7.29e-05,0,0,,,,,,,,,,,,,
0.005000,accel,,,,,,,,,,,,,,,,0,0,-9.80665,,,,,,,,,,
0.020000,mag,,,,,,,,,,,,,,,,,,,18270,1460,46390,,,,,,,
0.050000,air,,,,,,,,,,,,,,,,,,,,,,101325,0.5,15,,,,
1.000000,humidity,,,,,,,,,,,,,,,,,,,,,,,,,15,45,,
1.000000,imu_temp,,,,,,,,,,,,,,,,,,,,,,,,,,,25.5,
1.120000,nmea,,,,,,,,,,,,,,,,,,,,,,,,,,,,"$GPGGA,100000.00,5230.978,N,01322.662,E,1,08,0.9,34.5,M,39.5,M,,*4A"
2.000000,event,,,,,,,,,,,,,,,,,,,,,,,,,,,,"RECORD end frames 8 dropped 0"
CSV
# A tnav ins --config and IMU/GNSS rows (the ins readers' seeds).
cat > "$work/corpus/config.json" <<'JSON'
{"arw_deg_rt_h": [0.3, 0.3, 0.3], "lever_arm_m": [0, 0, 0.1], "nhc": false, "imu_frame": "fr\u0064",
 "end_s": 1E1, "start-s": -0.5, "imu": "a \"b\" \ud83d\ude00"}
JSON
printf '# t dthx dthy dthz dvx dvy dvz\n0.005 0 0 0 0 0 -0.049\n0.010,1e-5,-2E-6,0,0,0,-0.049\n' > "$work/corpus/imu.txt"
printf '0 0.2 -32.83 -68.79 700 5 5 10 nan nan nan\n' > "$work/corpus/nav.txt"
UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  "$work/fuzz_csv" -max_total_time="$secs" -max_len=4096 -timeout=10 -rss_limit_mb=1024 -error_exitcode=1 \
  -artifact_prefix="$work/artifacts/" -print_final_stats=1 "$work/corpus" 2>&1 | tail -n 25
exit "${PIPESTATUS[0]}"
