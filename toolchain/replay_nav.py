#!/usr/bin/env python3
"""The unit's navigation CSV (tetranav-sim --replay --out, or the QEMU image's) as a .nav file for tnav ins score.

Usage: replay_nav.py NAV.csv OUT.nav [--t0-s T0] [--end-s T1]
  --t0-s T0  added to every t_s: the log time of the recording's t = 0, which tnav log import --tnr prints
             ("from log time T0 s (t = 0)"), so the rows line up with the onboard solution's log time
  --end-s T1 rows up to log time T1 only (log171: 238.98, before the flip)
Rows before the unit is aligned, or without a position, are left out. Columns written: week t lat lon h vN vE vD
roll pitch yaw (week 0: tnav ins score joins on t). Exit 0, 1 on an unreadable or malformed CSV, 2 on bad arguments.
"""
import csv
import sys


def main(argv):
    args = argv[1:]
    t0, t1 = 0.0, float("inf")
    pos = []
    try:
        while args:
            a = args.pop(0)
            if a == "--t0-s":
                t0 = float(args.pop(0))
            elif a == "--end-s":
                t1 = float(args.pop(0))
            else:
                pos.append(a)
    except (IndexError, ValueError):
        print("replay_nav: error: --t0-s and --end-s take a number", file=sys.stderr)
        return 2
    if len(pos) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    cols = ["lat_deg", "lon_deg", "alt_m", "vn_mps", "ve_mps", "vd_mps", "roll_deg", "pitch_deg", "yaw_deg"]
    try:
        with open(pos[0], newline="") as f, open(pos[1], "w") as out:
            out.write("# week t lat lon h vN vE vD roll pitch yaw (the unit's solution)\n")
            for n, r in enumerate(csv.DictReader(f), 2):
                if r.get("aligned") != "1" or not r.get("lat_deg"):
                    continue
                t = float(r["t_s"]) + t0
                if t > t1:
                    break
                out.write("0 %.4f %s\n" % (t, " ".join(r[c] for c in cols)))
    except (OSError, KeyError, ValueError) as e:
        print(f"replay_nav: error: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
