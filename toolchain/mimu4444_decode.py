#!/usr/bin/env python3
"""The MIMU4444BT array experiments (../shared/data/array/mimu4444) through `tnav decode`, against the gyros.

For each experiment: every accelerometer is calibrated on its own from the 20 still poses (`tnav calibrate
accel`, chip frame, local gravity 9.8183 m/s^2), the calibrated readings of the bottom chips (IMUs 1, 3, 5, 7,
which read R v for a board-frame v, R = [[0,-1,0],[-1,0,0],[0,0,-1]], R^-1 = R) are rotated to the board frame,
and the whole recording is decoded with `tnav decode --filter` (accelerometers only) and with the algebraic
decoder. The reference is the mean of the eight gyros (board frame, their rest biases from segments.json
removed). Figures over the dynamic phase (from `i_dyn`): the fraction of samples with |omega| > 500 deg/s whose
decoded omega points the gyros' way (omega_dec . omega_gyro > 0), and the omega vector RMS error, over all
samples and over those where no gyro axis is within 1 % of its +-2000 deg/s range (saturated reference).

Tuning protocol: `--tune-on N` searches the filter's --alpha-walk on experiment N only; the figures of the other
experiment are then reported with the value chosen there (and vice versa). `--check` exits 1 unless the goals
hold on every experiment decoded (sign >= 95 %, RMS <= 480 deg/s); exit 77 when the data are absent (ctest skip).

Usage: mimu4444_decode.py --tnav build/host/bin/tnav [--data DIR] --work DIR [--experiments 1,2]
                          [--alpha-walk X] [--accel-noise X] [--alpha-tau S] [--iterations K] [--tune-on N]
                          [--algebraic] [--align] [--check]
"""
import argparse
import gzip
import json
import math
import os
import subprocess
import sys

N = 8
G_SITE = 9.8183  # m/s^2, KTH Stockholm (README of the data)
BOTTOM = (1, 3, 5, 7)
SAT_RADPS = 2000.0 * math.pi / 180.0 * 0.99


def rot_bottom(v):
    # R = [[0,-1,0],[-1,0,0],[0,0,-1]] is its own inverse.
    return (-v[1], -v[0], -v[2])


def run(cmd, check=True):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0 and not check:
        return None
    if r.returncode != 0:
        sys.exit("failed (%d): %s\n%s" % (r.returncode, " ".join(cmd), r.stderr))
    return r.stdout


def prepare(tnav, data, work, exp, align):
    """Calibrates the eight accelerometers and writes exp_N_array.csv (t_s, a1..a8 board frame) and
    exp_N_gyro.csv (t_s, mean gyro board frame, saturated flag). Returns i_dyn."""
    d = os.path.join(data, "exp_%d" % exp)
    seg = json.load(open(os.path.join(d, "segments.json")))
    wins = sorted(seg["windows"], key=lambda w: w["i0"])
    bias_g = seg["gyro_bias_board_radps"]
    dirs = {}
    with open(os.path.join(d, "consensus_directions.csv")) as cf:
        cf.readline()
        for line in cf:
            c = line.strip().split(",")
            dirs[int(c[0].lstrip("p"))] = tuple(float(x) for x in c[1:4])
    pose_files = [open(os.path.join(work, "exp_%d_chip%d_poses.csv" % (exp, i)), "w") for i in range(N)]
    for f in pose_files:
        f.write("pose,x,y,z,ref_x,ref_y,ref_z\n" if align else "pose,x,y,z\n")
    with gzip.open(os.path.join(d, "decoded.csv.gz"), "rt") as f:
        f.readline()
        wi = 0
        for i, line in enumerate(f):
            while wi < len(wins) and i >= wins[wi]["i1"]:
                wi += 1
            if wi >= len(wins):
                break
            if i >= wins[wi]["i0"]:
                c = line.rstrip("\n").split(",")
                o = wins[wi]["orientation"]
                for k in range(N):
                    b = 1 + 6 * k
                    ref = ""
                    if align:  # the pose's direction in this chip's frame
                        ref = ",%.9f,%.9f,%.9f" % (rot_bottom(dirs[o]) if k in BOTTOM else dirs[o])
                    pose_files[k].write("%d,%s,%s,%s%s\n" % (o, c[b], c[b + 1], c[b + 2], ref))
    for f in pose_files:
        f.close()
    cal = []
    for k in range(N):
        js = run([tnav, "calibrate", "accel", "--input", os.path.join(work, "exp_%d_chip%d_poses.csv" % (exp, k)),
                  "--g-mps2", str(G_SITE), "--json"])
        with open(os.path.join(work, "exp_%d_chip%d_cal.json" % (exp, k)), "w") as jf:
            jf.write(js)
        j = json.loads(js)
        cal.append((j["bias"], j["matrix"], j["verdict"]["text"], j["residual_rms"]))
    arr = open(os.path.join(work, "exp_%d_array.csv" % exp), "w")
    gyr = open(os.path.join(work, "exp_%d_gyro.csv" % exp), "w")
    arr.write("t_s," + ",".join("a%d%s_mps2" % (k + 1, a) for k in range(N) for a in "xyz") + "," +
              ",".join("g%d%s_radps" % (k + 1, a) for k in range(N) for a in "xyz") + "\n")
    gyr.write("t_s,omegax_radps,omegay_radps,omegaz_radps,saturated\n")
    with gzip.open(os.path.join(d, "decoded.csv.gz"), "rt") as f:
        f.readline()
        for line in f:
            c = line.rstrip("\n").split(",")
            acc, gy = [], []
            mean = [0.0, 0.0, 0.0]
            sat = 0
            for k in range(N):
                b = 1 + 6 * k
                raw = [float(x) for x in c[b:b + 3]]
                bias, m, _, _ = cal[k]
                u = [raw[j] - bias[j] for j in range(3)]
                v = tuple(sum(m[r][j] * u[j] for j in range(3)) for r in range(3))
                g = tuple(float(x) for x in c[b + 3:b + 6])
                if max(abs(x) for x in g) >= SAT_RADPS:
                    sat = 1
                if k in BOTTOM:
                    v = rot_bottom(v)
                    g = rot_bottom(g)
                g = tuple(g[j] - bias_g[k][j] for j in range(3))
                acc.extend(v)
                gy.extend(g)
                for j in range(3):
                    mean[j] += g[j] / N
            arr.write(c[0] + "," + ",".join("%.6f" % x for x in acc) + "," + ",".join("%.6f" % x for x in gy) + "\n")
            gyr.write("%s,%.6f,%.6f,%.6f,%d\n" % (c[0], mean[0], mean[1], mean[2], sat))
    arr.close()
    gyr.close()
    # The algebraic decoder's input: the accelerometer columns only.
    with open(os.path.join(work, "exp_%d_array.csv" % exp)) as src, \
            open(os.path.join(work, "exp_%d_accel.csv" % exp), "w") as dst:
        for line in src:
            dst.write(",".join(line.rstrip("\n").split(",")[:1 + 3 * N]) + "\n")
    return seg["i_dyn"], cal


def evaluate(work, exp, decoded, i_dyn):
    """Sign fraction (|omega| > 500 deg/s) and vector RMS error (deg/s), all and unsaturated dynamic samples."""
    fast = right = 0
    sq_all = sq_ok = 0.0
    n_all = n_ok = 0
    with open(os.path.join(work, "exp_%d_gyro.csv" % exp)) as g, open(decoded) as o:
        g.readline()
        o.readline()
        for i, (lg, lo) in enumerate(zip(g, o)):
            if i < i_dyn:
                continue
            gv = [float(x) for x in lg.split(",")[1:5]]
            ov = [float(x) for x in lo.split(",")[7:10]]
            ref = gv[:3]
            e2 = sum((ov[j] - ref[j]) ** 2 for j in range(3))
            sq_all += e2
            n_all += 1
            if gv[3] == 0:
                sq_ok += e2
                n_ok += 1
            if math.sqrt(sum(x * x for x in ref)) > 500 * math.pi / 180:
                fast += 1
                if sum(ov[j] * ref[j] for j in range(3)) > 0:
                    right += 1
    deg = 180 / math.pi
    return {"sign": right / fast, "fast": fast, "rms_all": math.sqrt(sq_all / n_all) * deg, "n_all": n_all,
            "rms_unsat": math.sqrt(sq_ok / n_ok) * deg, "n_unsat": n_ok}


def decode(tnav, work, exp, alpha_walk, accel_noise, tag, algebraic=False, alpha_tau=0.0, check=True, iterations=1):
    out = os.path.join(work, "exp_%d_%s.csv" % (exp, tag))
    pos = os.path.join(work, "positions_m.csv")
    if algebraic:
        run([tnav, "decode", "--input", os.path.join(work, "exp_%d_accel.csv" % exp), "--positions", pos,
             "--output", out])
    else:
        if run([tnav, "decode", "--filter", "--input", os.path.join(work, "exp_%d_accel.csv" % exp), "--positions", pos,
             "--accel-noise", str(accel_noise), "--alpha-walk", str(alpha_walk), "--alpha-tau", str(alpha_tau),
             "--accel-limit", "156", "--iterations", str(iterations), "--output", out], check) is None:
            return None
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--tnav", required=True)
    ap.add_argument("--data", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared",
                                                   "data", "array", "mimu4444"))
    ap.add_argument("--work", required=True)
    ap.add_argument("--experiments", default="1,2")
    ap.add_argument("--alpha-walk", type=float, default=None)
    ap.add_argument("--accel-noise", type=float, default=0.04)
    ap.add_argument("--alpha-tau", type=float, default=0.0)
    ap.add_argument("--iterations", type=int, default=1)
    ap.add_argument("--tune-on", type=int, default=None)
    ap.add_argument("--algebraic", action="store_true")
    ap.add_argument("--align", action="store_true")
    ap.add_argument("--check", action="store_true")
    a = ap.parse_args()
    if not os.path.isfile(os.path.join(a.data, "exp_1", "decoded.csv.gz")):
        print("MIMU4444 data not found in %s: skipped" % a.data)
        return 77
    os.makedirs(a.work, exist_ok=True)
    with open(os.path.join(a.data, "positions_m.csv")) as s, open(os.path.join(a.work, "positions_m.csv"), "w") as d:
        d.write(s.read())
    exps = [int(x) for x in a.experiments.split(",")]
    prepared = {}
    for e in exps:
        i_dyn, cal = prepare(a.tnav, a.data, a.work, e, a.align)
        prepared[e] = i_dyn
        print("exp_%d: accelerometer fits %s, residual %s m/s^2" %
              (e, " ".join(c[2] for c in cal), " ".join("%.4f" % c[3] for c in cal)))
    if a.tune_on is not None:
        best = None
        for noise in (0.04, 0.1, 0.2):
            for tau in (0.0, 0.1):
                for aw in (30, 100, 300, 1000):
                    out = decode(a.tnav, a.work, a.tune_on, aw, noise, "tune", alpha_tau=tau, check=False,
                                 iterations=a.iterations)
                    if out is None:
                        print("tune on exp_%d: --accel-noise %g --alpha-tau %g --alpha-walk %g: diverged" %
                              (a.tune_on, noise, tau, aw))
                        continue
                    r = evaluate(a.work, a.tune_on, out, prepared[a.tune_on])
                    print("tune on exp_%d: --accel-noise %g --alpha-tau %g --alpha-walk %g: sign %.4f, RMS %.1f deg/s "
                          "(unsaturated %.1f)" % (a.tune_on, noise, tau, aw, r["sign"], r["rms_all"], r["rms_unsat"]))
                    if best is None or r["rms_all"] < best[3]:
                        best = (noise, tau, aw, r["rms_all"])
        print("chosen on exp_%d: --accel-noise %g --alpha-tau %g --alpha-walk %g" % ((a.tune_on,) + best[:3]))
        return 0
    ok = True
    for e in exps:
        aw = a.alpha_walk if a.alpha_walk is not None else 1000.0
        r = evaluate(a.work, e, decode(a.tnav, a.work, e, aw, a.accel_noise, "filter", alpha_tau=a.alpha_tau,
                                       iterations=a.iterations), prepared[e])
        print("exp_%d filter (--alpha-walk %g --accel-noise %g --alpha-tau %g --iterations %d): sign right %.2f %% of %d samples > 500 deg/s; "
              "omega RMS %.0f deg/s (%d samples), %.0f deg/s without saturated gyros (%d)" %
              (e, aw, a.accel_noise, a.alpha_tau, a.iterations, 100 * r["sign"], r["fast"], r["rms_all"], r["n_all"], r["rms_unsat"], r["n_unsat"]))
        ok = ok and r["sign"] >= 0.95 and r["rms_all"] <= 480
        if a.algebraic:
            ra = evaluate(a.work, e, decode(a.tnav, a.work, e, 0, 0, "algebraic", algebraic=True), prepared[e])
            print("exp_%d algebraic decoder: sign right %.2f %%; omega RMS %.0f deg/s, %.0f without saturated gyros" %
                  (e, 100 * ra["sign"], ra["rms_all"], ra["rms_unsat"]))
    if a.check and not ok:
        print("goals not met (sign >= 95 %, RMS <= 480 deg/s)")
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
