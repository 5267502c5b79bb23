#!/usr/bin/env python3
"""Self-calibration of the MIMU4444 board across its experiments (docs/accel_array.md).

For each experiment in ../shared/data/array/mimu4444 it writes the session tnav calibrate array --self reads
(t_s, pose: the orientation's label inside the still windows of segments.json and empty elsewhere, then the
eight chips' accelerometer and gyro readings in their own axes, 1-based), runs the self-calibration, and then
scores every calibration on every experiment, independently of tnav (numpy-free, plain Python):

- accelerometer magnitude error: per chip, the RMS over the experiment's still poses of
  |matrix (mean raw - bias)| - g (local gravity 9.8183 m/s^2);
- gyro scale against the board's consensus: in the experiment's unsaturated motion (|omega| > 1 rad/s), each
  calibrated gyro's least-squares gain onto the consensus (the mean of the eight calibrated gyros, board
  frame), minus 1; also for the uncalibrated chips (nominal scale, bias from the still poses).

- the chips' change between the experiments, calibration-free: both open with the same board attitude
  (orientation 0, directions within 0.03 deg); per chip, the magnitude of its mean raw reading there,
  experiment B minus experiment A (a chip that did not change reads the same magnitude).

--accel-motion passes the option on (the accelerometers fitted to the still poses and the motion together).

usage: mimu4444_selfcal.py --tnav build/host/bin/tnav --work /tmp/mimu_self [--data DIR] [--experiments 1 2]
                           [--accel-motion]
"""
import argparse
import gzip
import json
import math
import os
import subprocess
import sys

G_LOCAL = 9.8183
SAT_MPS2 = 156.0  # +-16 g: 32767 counts at 9.80665/2048 m/s^2 per count is 156.9 m/s^2
SAT_RADPS = 34.8  # +-2000 deg/s: 32767 counts at pi/180/16.4 rad/s per count is 34.87 rad/s
R_BOTTOM = [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]


def mat_vec(m, v):
    return [sum(m[i][j] * v[j] for j in range(3)) for i in range(3)]


def write_session(data_dir, exp, path):
    seg = json.load(open(os.path.join(data_dir, "exp_%d" % exp, "segments.json")))
    label = {}
    for w in seg["windows"]:
        for i in range(w["i0"], w["i1"]):
            label[i] = "o%d" % w["orientation"]
    rows = []
    with gzip.open(os.path.join(data_dir, "exp_%d" % exp, "decoded.csv.gz"), "rt") as f, open(path, "w") as out:
        f.readline()
        head = ["t_s", "pose"]
        for i in range(1, 9):
            head += ["a%d%s_mps2" % (i, a) for a in "xyz"]
        for i in range(1, 9):
            head += ["g%d%s_radps" % (i, a) for a in "xyz"]
        out.write(",".join(head) + "\n")
        for k, line in enumerate(f):
            c = line.strip().split(",")
            acc = [c[1 + 6 * i + j] for i in range(8) for j in range(3)]
            gyr = [c[4 + 6 * i + j] for i in range(8) for j in range(3)]
            out.write(",".join([c[0], label.get(k, "")] + acc + gyr) + "\n")
            rows.append((label.get(k, ""), [float(x) for x in acc], [float(x) for x in gyr]))
    return rows


def score(cal, rows):
    """Magnitude errors (m/s^2, per chip) on the still poses and gyro gains onto the consensus."""
    poses = {}
    for lab, a, _ in rows:
        if lab:
            p = poses.setdefault(lab, [[0.0] * 24, 0])
            p[0] = [x + y for x, y in zip(p[0], a)]
            p[1] += 1
    mag = []
    for i in range(8):
        s = cal["sensors"][i]
        e2 = []
        for lab, (sm, n) in poses.items():
            raw = [sm[3 * i + j] / n - s["bias"][j] for j in range(3)]
            e2.append((math.sqrt(sum(x * x for x in mat_vec(s["matrix"], raw))) - G_LOCAL) ** 2)
        mag.append(math.sqrt(sum(e2) / len(e2)))
    num = [0.0] * 8
    den = 0.0
    for lab, a, g in rows:
        if lab or max(abs(x) for x in g) >= SAT_RADPS or max(abs(x) for x in a) >= SAT_MPS2:
            continue
        w = []
        for i in range(8):
            gi = cal["gyros"][i]
            w.append(mat_vec(gi["matrix"], [g[3 * i + j] - gi["bias"][j] for j in range(3)]))
        c = [sum(w[i][j] for i in range(8)) / 8 for j in range(3)]
        if math.sqrt(sum(x * x for x in c)) < 1.0:
            continue
        den += sum(x * x for x in c)
        for i in range(8):
            num[i] += sum(w[i][j] * c[j] for j in range(3))
    return mag, [x / den - 1 for x in num]


def pose_magnitudes(rows, label):
    """Per chip, the magnitude of the mean raw reading over the rows of one still pose (m/s^2)."""
    sm, n = [0.0] * 24, 0
    for lab, a, _ in rows:
        if lab == label:
            sm = [x + y for x, y in zip(sm, a)]
            n += 1
    return [math.sqrt(sum((sm[3 * i + j] / n) ** 2 for j in range(3))) for i in range(8)]


def nominal_cal(rows):
    """The uncalibrated board: nominal scales, chip axes turned to the board frame, gyro bias at rest."""
    still = [g for lab, _, g in rows if lab]
    cal = {"sensors": [], "gyros": []}
    for i in range(8):
        m = R_BOTTOM if i % 2 else [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
        b = [sum(g[3 * i + j] for g in still) / len(still) for j in range(3)]
        cal["sensors"].append({"matrix": m, "bias": [0, 0, 0]})
        cal["gyros"].append({"matrix": m, "bias": b})
    return cal


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--tnav", required=True)
    ap.add_argument("--work", required=True)
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--data", default=os.path.join(here, "..", "..", "shared", "data", "array", "mimu4444"))
    ap.add_argument("--positions", default=os.path.join(here, "..", "tests", "data", "array", "mimu4444_array.csv"))
    ap.add_argument("--experiments", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--accel-motion", action="store_true")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    rows, cals = {}, {}
    for e in a.experiments:
        path = os.path.join(a.work, "exp_%d_self.csv" % e)
        rows[e] = write_session(a.data, e, path)
        cmd = [a.tnav, "calibrate", "array", "--self", "--input", path, "--positions", a.positions, "--g-mps2",
               str(G_LOCAL), "--saturation-mps2", str(SAT_MPS2), "--saturation-radps", str(SAT_RADPS), "--json"] + (["--accel-motion"] if a.accel_motion else [])
        print(" ".join(cmd))
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode not in (0, 1) or not r.stdout:
            sys.exit("tnav failed: " + r.stderr)
        open(os.path.join(a.work, "exp_%d_self.json" % e), "w").write(r.stdout)
        cals[e] = json.loads(r.stdout)
        c = cals[e]
        print("exp %d: verdict %s; positions (mm): %s" % (e, c["verdict"]["text"], " ".join(
            "(%.2f %.2f %.2f +- %.3f)" % tuple([1e3 * x for x in p["position_m"]] + [1e3 * max(p["std_m"])])
            for p in c["positions"])))
        for reason in c["verdict"]["reasons"]:
            print("  - " + reason)
    for e in a.experiments:
        mag, gain = score(nominal_cal(rows[e]), rows[e])
        print("exp %d uncalibrated: gyro gain onto the consensus -1: %s %%" % (
            e, " ".join("%+.3f" % (100 * x) for x in gain)))
        for c in a.experiments:
            mag, gain = score(cals[c], rows[e])
            print("calibrated on exp %d, scored on exp %d: accel magnitude error rms (mg) %s (worst %.3f); "
                  "gyro gain -1 (%%) %s (worst %.3f)" % (
                      c, e, " ".join("%.3f" % (1e3 * m / 9.80665) for m in mag), max(mag) * 1e3 / 9.80665,
                      " ".join("%+.3f" % (100 * x) for x in gain), 100 * max(abs(x) for x in gain)))


    e0 = a.experiments[0]
    for e in a.experiments[1:]:
        m0, m1 = pose_magnitudes(rows[e0], "o0"), pose_magnitudes(rows[e], "o0")
        print("same attitude (orientation 0), |mean raw| exp %d - exp %d (mg): %s" % (
            e, e0, " ".join("%+.2f" % (1e3 * (y - x) / 9.80665) for x, y in zip(m0, m1))))


if __name__ == "__main__":
    main()
