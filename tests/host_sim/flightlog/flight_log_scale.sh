#!/usr/bin/env bash
# Slow checks of the flight-log reader, not run by ctest (docs/performance.md "Flight logs"):
#   1. memory: `tnav log info` and `tnav log import` on a generated 1 GB DataFlash log (log171.bin written ~350
#      times over, FMT block included, so every copy decodes) keep the peak RSS they have on log171.bin itself;
#   2. speed: `tnav log import` of a 10-minute flight (log171.bin's messages three times over with the log times
#      shifted so that they keep increasing: 729 s) in under 2 s.
# Usage: tests/host_sim/flightlog/flight_log_scale.sh BUILD_DIR [SHARED_DIR]   (needs /usr/bin/time and about 1.1 GB in $TMPDIR)
# Exit 0 when both hold, 1 otherwise.
set -euo pipefail
build=${1:?build dir, e.g. build/host}
shared=${2:-$(dirname "$0")/../../../shared/data/flight/log171}
tnav="$build/bin/tnav"
log="$shared/log171.bin"
work=$(mktemp -d "${TMPDIR:-/tmp}/tnav_flight_scale_XXXXXX")
trap 'rm -rf "$work"' EXIT
rss() {  # peak RSS (kB) and wall time (s) of a command
  /usr/bin/time -f '%M %e' -o "$work/time" "$@" > /dev/null 2>&1
  cat "$work/time"
}
size=$(stat -c %s "$log")
copies=$(( (1000000000 + size - 1) / size ))
for _ in $(seq "$copies"); do cat "$log"; done > "$work/big.bin"
read -r small_info _ < <(rss "$tnav" log info "$log")
read -r big_info big_info_s < <(rss "$tnav" log info "$work/big.bin")
read -r small_imp _ < <(rss "$tnav" log import "$log" "$work/small")
read -r big_imp big_imp_s < <(rss "$tnav" log import "$work/big.bin" "$work/big")
rm -f "$work/big.bin"
echo "1 GB log ($copies copies, $(( copies * size )) bytes): log info peak RSS ${big_info} kB (${big_info_s} s) vs ${small_info} kB on log171.bin; log import ${big_imp} kB (${big_imp_s} s) vs ${small_imp} kB"
python3 - "$log" "$work/flight10.bin" <<'PY'
import struct, sys
CH = {'b': 'b', 'B': 'B', 'h': 'h', 'H': 'H', 'i': 'i', 'I': 'I', 'f': 'f', 'd': 'd', 'n': '4s', 'N': '16s',
      'Z': '64s', 'c': 'h', 'C': 'H', 'e': 'i', 'E': 'I', 'L': 'i', 'M': 'B', 'q': 'q', 'Q': 'Q', 'a': '32h'}
data = open(sys.argv[1], 'rb').read()
fmts = {128: ('FMT', 'BBnNZ', ['Type', 'Length', 'Name', 'Format', 'Columns'], 89)}
msgs, i = [], 0
while i + 3 <= len(data):
    if data[i] != 0xA3 or data[i + 1] != 0x95 or data[i + 2] not in fmts:
        i += 1
        continue
    name, fmt, cols, n = fmts[data[i + 2]]
    body = data[i:i + n]
    if data[i + 2] == 128:
        t, ln, nm, f, c = struct.unpack('<BB4s16s64s', body[3:])
        fmts[t] = (nm.rstrip(b'\0').decode(), f.rstrip(b'\0').decode(), c.rstrip(b'\0').decode().split(','), ln)
    msgs.append((data[i + 2], body))
    i += n
span_ms = 243000
out = bytearray()
for copy in range(3):
    for t, body in msgs:
        name, fmt, cols, n = fmts[t]
        if copy > 0 and t == 128:
            continue
        code = '<' + ''.join(CH[c] for c in fmt)
        v = list(struct.unpack(code, body[3:]))
        # the time fields: boot ms (TimeMS, and GPS's T, whose TimeMS is its time of week)
        for k, col in enumerate(cols):
            if col == 'T' or (col == 'TimeMS' and name not in ('GPS', 'GPS2')):
                v[k] += copy * span_ms
        out += body[:3] + struct.pack(code, *v)
open(sys.argv[2], 'wb').write(out)
PY
read -r _ imp10_s < <(rss "$tnav" log import "$work/flight10.bin" "$work/f10")
rows=$(grep -vc '^#' "$work/f10/imu.txt")
echo "10-minute flight ($(stat -c %s "$work/flight10.bin") bytes, $rows IMU rows): log import ${imp10_s} s"
ok=1
awk -v a="$big_info" -v b="$small_info" -v c="$big_imp" -v d="$small_imp" 'BEGIN { exit !(a < 1.2 * b + 2048 && c < 1.2 * d + 2048) }' || { echo "memory grows with the log"; ok=0; }
awk -v s="$imp10_s" 'BEGIN { exit !(s < 2.0) }' || { echo "import of the 10-minute flight took ${imp10_s} s (limit 2 s)"; ok=0; }
[[ $ok == 1 ]]
