#!/usr/bin/env bash
# Builds the PX4 ULog reader's libFuzzer target (tests/fuzz/fuzz_ulog.cpp: host_sim/flightlog/ulog_reader.cpp) with
# clang (-fsanitize=fuzzer,address,undefined; host code, so exceptions on) and runs it for a bounded time, seeded
# with small logs cut from the excerpt in tests/data/flight: the header and flag bits with the definitions,
# subscriptions and a few data messages of each mapped topic, the excerpt's head, and a log with appended data.
# Usage: run_fuzz_ulog.sh SOURCE_DIR WORK_DIR [SECONDS]
# Exit: 0 clean run, 77 clang/libFuzzer not available (ctest SKIP), anything else a crash or build failure.
set -euo pipefail
src=${1:?source dir}
work=${2:?work dir}
secs=${3:-10}
source "$src/tests/fuzz/fuzz_common.sh"
fuzz_build fuzz_ulog -isystem /usr/include/eigen3 -- "$src/tests/fuzz/fuzz_ulog.cpp" \
  "$src/host_sim/flightlog/ulog_reader.cpp"
python3 - "$src/tests/data/flight/ulog_excerpt.ulg" "$work/corpus" <<'PY'
import struct, sys
log = open(sys.argv[1], 'rb').read()
out = sys.argv[2]
msgs, p = [], 16
while p + 3 <= len(log):
    size, kind = struct.unpack_from('<HB', log, p)
    msgs.append((p, chr(kind), log[p:p + 3 + size]))
    p += 3 + size
head = log[:16]
flags = [m for _, k, m in msgs if k == 'B']
formats = {m[3:].split(b':')[0]: m for _, k, m in msgs if k == 'F'}
topics = [b'sensor_combined', b'vehicle_gps_position', b'vehicle_magnetometer', b'vehicle_air_data', b'airspeed',
          b'vehicle_attitude', b'vehicle_local_position', b'wind_estimate']
for topic in topics:
    subs = [m for _, k, m in msgs if k == 'A' and m[6:] == topic]
    if not subs:
        continue
    msg_id = subs[0][4:6]
    data = [m for _, k, m in msgs if k == 'D' and m[3:5] == msg_id][:4]
    seed = head + b''.join(flags) + formats[topic] + subs[0] + b''.join(data)
    open(f'{out}/{topic.decode()}', 'wb').write(seed)
# The head: info and the first parameters, the definitions cut short.
open(f'{out}/head', 'wb').write(log[:6000])
# Appended data: the flag bits set, an unfinished message, then a data message at the appended offset.
sc = open(f'{out}/sensor_combined', 'rb').read()
body = bytearray(sc)
body[16 + 3 + 8] = 1
unfinished = struct.pack('<HB', 300, ord('D')) + b'\xaa' * 40
struct.pack_into('<Q', body, 16 + 3 + 16, len(body) + len(unfinished))
open(f'{out}/appended', 'wb').write(bytes(body) + unfinished + sc[-60:])
PY
fuzz_run fuzz_ulog 16384
