#!/usr/bin/env python3
"""Host/target agreement of two navigation CSVs (tetranav-sim --replay vs the QEMU image tetranav-replay.elf).

Usage: compare_replays.py HOST.csv TARGET.csv [--counts HOST_COUNTS TARGET_COUNTS]
       [--pos-tol-m 0.05] [--att-tol-deg 0.05] [--wind-tol-mps 0.05]

Rows are joined on t_s (both writers put a row on the same 0.1 s grid, stamped with the last inertial sample).
The columns are taken from the header, whatever NavSystem writes:
  * lat_deg/lon_deg/alt_m: position difference (north/east from the WGS84 radii, and up) <= --pos-tol-m;
  * roll/pitch/yaw and *heading* columns: angle difference (wrapped) <= --att-tol-deg;
  * wind_n_mps/wind_e_mps/wind_speed_mps (present with the airspeed update on): difference <= --wind-tol-mps;
  * columns whose values are all integers (flags, fix, counts): identical on every row;
  * the first row with aligned=1: the same t_s;
  * every other column: the largest difference is printed (not checked).
--counts takes the two "counts: key=value ..." lines (tetranav-sim and the QEMU image print them at the end):
every key must be equal. Exit 0 when everything agrees, 1 otherwise (each failure printed), 2 on bad input.
"""
import csv
import math
import sys

A = 6378137.0
F = 1 / 298.257223563
E2 = F * (2 - F)


def read(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or "t_s" not in rows[0]:
        raise ValueError(f"{path}: no header with t_s")
    head = rows[0]
    body = {}
    for n, r in enumerate(rows[1:], 2):
        if len(r) != len(head):
            raise ValueError(f"{path}:{n}: {len(r)} fields, header has {len(head)}")
        body[r[head.index("t_s")]] = r
    return head, body


def counts(line):
    line = line.strip()
    if not line.startswith("counts:"):
        raise ValueError(f"not a counts line: {line!r}")
    return dict(kv.split("=", 1) for kv in line[len("counts:"):].split())


WIND_COLUMNS = ("wind_n_mps", "wind_e_mps", "wind_speed_mps")


def is_angle(name):
    return name.endswith("_deg") and name not in ("lat_deg", "lon_deg") and (
        name.startswith(("roll", "pitch", "yaw")) or "heading" in name)


def main(argv):
    args = argv[1:]
    pos_tol, att_tol, wind_tol, count_lines = 0.05, 0.05, 0.05, None
    files = []
    i = 0
    while i < len(args):
        a = args[i]
        if a == "--pos-tol-m":
            pos_tol = float(args[i + 1]); i += 2
        elif a == "--att-tol-deg":
            att_tol = float(args[i + 1]); i += 2
        elif a == "--wind-tol-mps":
            wind_tol = float(args[i + 1]); i += 2
        elif a == "--counts":
            count_lines = (args[i + 1], args[i + 2]); i += 3
        else:
            files.append(a); i += 1
    if len(files) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        hh, hb = read(files[0])
        th, tb = read(files[1])
    except (OSError, ValueError) as e:
        print(f"compare_replays: error: {e}", file=sys.stderr)
        return 2
    fails = []
    if hh != th:
        print("compare_replays: error: the two CSVs have different columns", file=sys.stderr)
        return 2
    common = sorted(set(hb) & set(tb), key=float)
    only = len(set(hb) ^ set(tb))
    if len(common) < 0.95 * max(len(hb), len(tb)):
        fails.append(f"only {len(common)} rows share a t_s ({len(hb)} host, {len(tb)} target)")
    col = {n: k for k, n in enumerate(hh)}
    num = lambda r, n: float(r[col[n]])
    int_cols = [n for n in hh if n != "t_s" and all(
        hb[t][col[n]].lstrip("-").isdigit() and tb[t][col[n]].lstrip("-").isdigit() for t in common)]
    # Alignment.
    if "aligned" in col:
        first = lambda b: next((t for t in sorted(b, key=float) if b[t][col["aligned"]] == "1"), None)
        fh, ft = first(hb), first(tb)
        print(f"first aligned row: host t_s={fh} target t_s={ft}")
        if fh != ft:
            fails.append(f"alignment at different times: host {fh}, target {ft}")
    worst = {}
    def note(name, d, t):
        if name not in worst or d > worst[name][0]:
            worst[name] = (d, t)
    for t in common:
        h, g = hb[t], tb[t]
        pos_cells = [c for c in ("lat_deg", "lon_deg", "alt_m") if c in col]
        if pos_cells and any(h[col[c]] == "" or g[col[c]] == "" for c in pos_cells):
            # No position on one side (attitude only, before the alignment): both must have none.
            if any(h[col[c]] != g[col[c]] for c in pos_cells):
                note("position (rows differing)", worst.get("position (rows differing)", (0, t))[0] + 1, t)
        elif {"lat_deg", "lon_deg"} <= col.keys():
            lat = math.radians(num(h, "lat_deg"))
            s2 = math.sin(lat) ** 2
            rn = A * (1 - E2) / (1 - E2 * s2) ** 1.5
            re = A / math.sqrt(1 - E2 * s2)
            dn = math.radians(num(g, "lat_deg") - num(h, "lat_deg")) * rn
            de = math.radians(num(g, "lon_deg") - num(h, "lon_deg")) * re * math.cos(lat)
            du = num(g, "alt_m") - num(h, "alt_m") if "alt_m" in col else 0.0
            note("position_m", math.sqrt(dn * dn + de * de + du * du), t)
        for n in hh:
            if n in ("t_s", "lat_deg", "lon_deg") or (n == "alt_m" and (h[col[n]] == "" or g[col[n]] == "")):
                continue
            if n in int_cols:
                if h[col[n]] != g[col[n]]:
                    note(n + " (rows differing)", worst.get(n + " (rows differing)", (0, t))[0] + 1, t)
                continue
            try:
                a, b = num(h, n), num(g, n)
            except ValueError:  # a text or empty cell (sensor_faults, an empty GPS column): compared as text
                if h[col[n]] != g[col[n]]:
                    note(n + " (rows differing)", worst.get(n + " (rows differing)", (0, t))[0] + 1, t)
                continue
            if is_angle(n):
                if "heading" in n and (a == -1.0 or b == -1.0):  # -1: no valid heading
                    d = 0.0 if a == b else 360.0
                else:
                    d = abs((b - a + 180.0) % 360.0 - 180.0)
            else:
                d = abs(b - a)
            note(n, d, t)
    print(f"rows compared: {len(common)} (rows without a partner: {only})")
    print(f"{'quantity':34s} {'largest difference':>20s}  at t_s   limit")
    for n in ["position_m", "position"] + [c for c in hh if c in worst or c + ' (rows differing)' in worst]:
        for key in (n, n + " (rows differing)"):
            if key not in worst:
                continue
            d, t = worst[key]
            limit = ""
            if key == "position_m":
                limit = f"{pos_tol}"
                if d > pos_tol:
                    fails.append(f"position differs by {d:.4f} m at t_s={t} (limit {pos_tol} m)")
            elif is_angle(key):
                limit = f"{att_tol}"
                if d > att_tol:
                    fails.append(f"{key} differs by {d:.4f} deg at t_s={t} (limit {att_tol} deg)")
            elif key in WIND_COLUMNS:
                limit = f"{wind_tol}"
                if d > wind_tol:
                    fails.append(f"{key} differs by {d:.4f} m/s at t_s={t} (limit {wind_tol} m/s)")
            elif key.endswith("(rows differing)"):
                limit = "0"
                if d > 0:
                    fails.append(f"{key.split()[0]} differs on {d:.0f} rows (first at t_s={t})")
            print(f"{key:34s} {d:20.6g}  {t:>7s}   {limit}")
    if count_lines:
        try:
            ch, ct = counts(count_lines[0]), counts(count_lines[1])
        except ValueError as e:
            print(f"compare_replays: error: {e}", file=sys.stderr)
            return 2
        print("counts host:   " + " ".join(f"{k}={v}" for k, v in ch.items()))
        print("counts target: " + " ".join(f"{k}={v}" for k, v in ct.items()))
        for k in sorted(set(ch) | set(ct)):
            if ch.get(k) != ct.get(k):
                fails.append(f"count {k}: host {ch.get(k)}, target {ct.get(k)}")
    for f in fails:
        print("FAIL " + f)
    print("AGREE" if not fails else f"DISAGREE ({len(fails)} failures)")
    return 1 if fails else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
