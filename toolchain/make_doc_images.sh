#!/bin/sh
# Regenerates the panel screenshot and the example plots shown in docs/panel.md and docs/plots.md:
#   docs/images/panel.png             headless Chromium on `tnav panel --replay --settings` of a circuit in a known
#                                     wind, AIR FUSION ON (tests/host_sim/tools/panel_browser_test.py --only wind)
#   docs/images/plot_calibration.png  tnav plot calibration on the imucal session (tests/data/calib/imucal)
#   docs/images/plot_replay.png       tnav plot replay on the 120 s demo drive with a 20 s GPS outage
#   docs/images/plot_ins.png          tnav plot ins: that replay against the generator's truth, outage shaded
#   docs/images/plot_decode.png       tnav plot decode: the array filter against the gyros on the MIMU4444 board
#                                     (only when ../shared/data/array/mimu4444 is present)
# Needs the host build (build/host/bin/tnav, tetranav-sim) and the packages of toolchain/setup.sh.
set -eu
cd "$(dirname "$0")/.."
BIN=build/host/bin
OUT=docs/images
mkdir -p "$OUT"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT

# The panel at the end of the windy circuit's replay (its wind compass showing the estimated wind; the test's
# wind part saves the screenshot as <name>_wind.png).
/usr/bin/python3 tests/host_sim/tools/panel_browser_test.py --tnav $BIN/tnav --sim $BIN/tetranav-sim --only wind \
  --screenshot "$W/panel.png"
cp "$W/panel_wind.png" "$OUT/panel.png"

# The imucal session: the six static poses with their known directions, each split into 4 chunks (docs/calibration.md).
awk -F, 'BEGIN { print "pose,x,y,z,ref_x,ref_y,ref_z"
                 d["x_p"]="1,0,0"; d["x_a"]="-1,0,0"; d["y_p"]="0,1,0"; d["y_a"]="0,-1,0"; d["z_p"]="0,0,1"; d["z_a"]="0,0,-1" }
         NR == FNR { if ($1 in d) n[$1]++; next }
         ($1 in d) { printf "%s#%d,%s,%s,%s,%s\n", $1, int((4 * s[$1]++) / n[$1]), $3, $4, $5, d[$1] }' \
  tests/data/calib/imucal/annotated_session.csv tests/data/calib/imucal/annotated_session.csv > "$W/imucal.csv"
$BIN/tnav plot calibration "$W/imucal.csv" --g-mps2 9.81 --size 900,400 --out "$OUT/plot_calibration.png"

# The demo drive without GPS sentences from 70 s to 90 s, replayed; solution and truth as .nav files.
$BIN/tnav log synth "$W/demo.tnr" --truth "$W/truth.csv" > /dev/null
$BIN/tnav log convert "$W/demo.tnr" "$W/demo.csv" > /dev/null
awk -F, '!($2 == "nmea" && $1 >= 70 && $1 < 90)' "$W/demo.csv" > "$W/outage.csv"
$BIN/tnav log convert "$W/outage.csv" "$W/outage.tnr" > /dev/null
$BIN/tetranav-sim --replay "$W/outage.tnr" --out "$W/nav.csv" < /dev/null > /dev/null
$BIN/tnav plot replay "$W/nav.csv" --size 960,700 --out "$OUT/plot_replay.png"
awk -F, 'NR > 1 && $2 == 1 { print 0, $1, $3, $4, $5, $6, $7, $8, $9, $10, $11 }' "$W/nav.csv" > "$W/solution.nav"
awk -F, 'NR > 1 { print 0, $1, $2, $3, $4, $5, $6, $7, $8, $9, $10 }' "$W/truth.csv" > "$W/truth.nav"
echo "70 90" > "$W/outages.txt"
$BIN/tnav plot ins "$W/solution.nav" "$W/truth.nav" --outages "$W/outages.txt" --size 860,760 --out "$OUT/plot_ins.png"

# The MIMU4444 experiment 2 decoded from its accelerometers by the array filter (docs/accel_array.md).
if /usr/bin/python3 toolchain/mimu4444_decode.py --tnav $BIN/tnav --work "$W/mimu" --experiments 2 \
     --accel-noise 0.2 --alpha-walk 1000 --iterations 4 > /dev/null; then
  $BIN/tnav plot decode "$W/mimu/exp_2_filter.csv" "$W/mimu/exp_2_gyro.csv" --from 540 --to 543 --size 1000,700 \
    --out "$OUT/plot_decode.png"
else
  echo "make_doc_images: ../shared/data/array/mimu4444 absent: plot_decode.png kept"
fi
ls -l "$OUT"
