#!/usr/bin/env python3
"""Leave-one-out cross-validation of the consistency monitor's noise adaptation (InsParams noise_scale_max,
adapt_after) over the shared GNSS/INS sets: NaveGo (synthetic car), log171 (ArduCopter), autoflpy (ArduPlane
SITL). docs/estimator.md, "Cross-validation of the adaptation's bound and persistence".

Each grid point runs `tnav ins` on each set with GNSS throughout and with the set's outages, scored by
`tnav ins score` (NaveGo against its truth, the flights against the onboard solution, as in docs/estimator.md):
horizontal RMS, yaw RMS, RMS over the outages of the largest horizontal drift. A set's error at a point is
the mean of its three figures divided by those of the current defaults (30, 300). For each set held out in
turn the point with the lowest mean error over the other two is chosen and the held-out set's figures at that
point are reported.

usage: toolchain/cv_consistency.py path/to/tnav [SHARED_DATA_DIR] [--json]
"""
import itertools
import json
import os
import subprocess
import sys
import tempfile

SCALES = [3, 10, 30, 100]
PERSIST = [100, 300, 1000]
DEFAULT = (30, 300)

NAVEGO_FLAGS = ("--imu-rate-hz 200 --arw-deg-rt-h 2 --vrw-mps-rt-h 0.2 --gyro-bias-std-deg-h 25.2 "
                "--accel-bias-std-mgal 196.133 --bias-corr-time-s 100 --gyro-bias-init-deg-h 10800,10800,10800 "
                "--gyro-bias-init-std-deg-h 623.5 --accel-bias-init-mps2 0.4903325,0.4903325,0.4903325 "
                "--accel-bias-init-std-mgal 2831 "
                "--init-lla-deg-m -32.830773999564556,-68.7927820001382,700.0000000009271 "
                "--init-vel-ned-mps 0.019318516525781367,-0.005176380902050415,0 --init-att-deg 0,0,-15").split()


def sets(shared):
    d = os.path.join(shared, "ins/navego-synth-adis16405")
    out = {"navego": dict(imu=["--imu", d + "/imu.txt"] + NAVEGO_FLAGS, full=d + "/gnss.txt",
                          outage=d + "/gnss_outage.txt", truth=d + "/truth.nav", outages=d + "/outages.txt")}
    for name in ("log171", "autoflpy"):
        f = os.path.join(shared, "flight", name)
        out[name] = dict(imu=["--imu", f + "/imu.txt", "--baro", f + "/baro.txt"], full=f + "/gnss.txt",
                         outage=f + "/gnss_outage.txt", truth=f + "/reference.nav", outages=f + "/outages.txt")
    return out


def run(tnav, args):
    r = subprocess.run([tnav] + args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("cv_consistency: %s failed: %s" % (" ".join(args[:6]), r.stderr.strip()))
    return r.stdout


def figures(tnav, s, point, tmp):
    flags = ["--noise-scale-max", str(point[0]), "--adapt-after", str(point[1])]
    full, outage = os.path.join(tmp, "f.nav"), os.path.join(tmp, "o.nav")
    run(tnav, ["ins"] + s["imu"] + ["--gnss", s["full"], "--out", full] + flags)
    run(tnav, ["ins"] + s["imu"] + ["--gnss", s["outage"], "--out", outage] + flags)
    a = json.loads(run(tnav, ["ins", "score", full, s["truth"], "--json"]))
    b = json.loads(run(tnav, ["ins", "score", outage, s["truth"], "--outages", s["outages"], "--json"]))
    return [a["pos_h_rms_m"], a["yaw_rms_deg"], b["outage_h_rms_of_max_m"]]


def main():
    args = [a for a in sys.argv[1:] if a != "--json"]
    if not args:
        sys.exit(__doc__.strip().splitlines()[-1])
    tnav = os.path.abspath(args[0])
    shared = args[1] if len(args) > 1 else os.path.join(os.path.dirname(__file__), "../../shared/data")
    grid = list(itertools.product(SCALES, PERSIST))
    data = sets(shared)
    fig = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, s in data.items():
            for p in grid:
                fig[name, p] = figures(tnav, s, p, tmp)
    err = {(n, p): sum(f / d for f, d in zip(fig[n, p], fig[n, DEFAULT])) / 3 for n in data for p in grid}
    res = {"grid": grid, "held_out": {}}
    for h in data:
        train = [n for n in data if n != h]
        best = min(grid, key=lambda p: (sum(err[n, p] for n in train), p != DEFAULT))
        res["held_out"][h] = {"chosen": best, "figures": fig[h, best], "default_figures": fig[h, DEFAULT]}
    res["chosen_all"] = min(grid, key=lambda p: (sum(err[n, p] for n in data), p != DEFAULT))
    res["table"] = {"%s %d/%d" % (n, p[0], p[1]): fig[n, p] for n in data for p in grid}
    if "--json" in sys.argv:
        print(json.dumps(res, indent=1))
        return
    print("figures: horizontal RMS m, yaw RMS deg, outage RMS of max m")
    for h, r in res["held_out"].items():
        print("%-9s held out: chosen bound %g persistence %d -> %s (defaults %s)" % (
            h, r["chosen"][0], r["chosen"][1], ", ".join("%.3f" % x for x in r["figures"]),
            ", ".join("%.3f" % x for x in r["default_figures"])))
    print("choice over all three sets: bound %g, persistence %d" % res["chosen_all"])
    for k, v in res["table"].items():
        print("  %-18s %s" % (k, ", ".join("%.3f" % x for x in v)))


if __name__ == "__main__":
    main()
