#!/usr/bin/env python3
"""The MIMU4444 chips' still-pose fits, experiment by experiment (docs/accel_array.md), independent of tnav.

Per chip, a magnitude-only fit of its mean raw reading over each still pose (|U (y - b)| = g, U upper
triangular, b the bias: 9 parameters, Gauss-Newton, plain Python) on exp_1, on exp_2 and on the poses of both;
each fit scored on both experiments (RMS of |U (y - b)| - g over the poses, mg), the z biases' difference and the
fits' bias standard errors (sigma^2 (J^T J)^-1). Then two variants of the still block, scored across the
experiments: each pose weighted by its own noise (within-pose scatter over sqrt(samples)), and the poses beyond
2.5 x the RMS residual dropped and refitted.

usage: mimu4444_still_fits.py --work /tmp/mimu_still [--data DIR]
"""
import argparse
import math
import os

import mimu4444_selfcal as m

G = m.G_LOCAL
MG = 1e3 / 9.80665


def pose_stats(rows):
    """Per still pose: mean raw reading (24 values), per-value variance, sample count."""
    poses = {}
    for lab, a, _ in rows:
        if lab:
            p = poses.setdefault(lab, [[0.0] * 24, [0.0] * 24, 0])
            p[0] = [x + y for x, y in zip(p[0], a)]
            p[1] = [x + y * y for x, y in zip(p[1], a)]
            p[2] += 1
    out = []
    for sm, sq, n in poses.values():
        mean = [s / n for s in sm]
        out.append((mean, [max(q / n - u * u, 0.0) for q, u in zip(sq, mean)], n))
    return out


def solve(a, b):
    n = len(b)
    x = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(x[r][c]))
        x[c], x[p] = x[p], x[c]
        for r in range(n):
            if r != c:
                f = x[r][c] / x[c][c]
                x[r] = [u - f * v for u, v in zip(x[r], x[c])]
    return [x[i][n] / x[i][i] for i in range(n)]


def resid(p, ys):
    u = [[p[0], p[1], p[2]], [0, p[3], p[4]], [0, 0, p[5]]]
    return [math.sqrt(sum(v * v for v in m.mat_vec(u, [y[j] - p[6 + j] for j in range(3)]))) - G for y in ys]


def jacobian(p, ys):
    r = resid(p, ys)
    jac = []
    for k in range(9):
        q = p[:]
        q[k] += 1e-7
        jac.append([(a - b) / 1e-7 for a, b in zip(resid(q, ys), r)])
    return r, jac


def fit(ys, ws=None):
    ws = ws or [1.0] * len(ys)
    p = [1, 0, 0, 1, 0, 1, 0, 0, 0]
    for _ in range(30):
        r, jac = jacobian(p, ys)
        a = [[sum(ws[t] * jac[i][t] * jac[j][t] for t in range(len(ys))) for j in range(9)] for i in range(9)]
        b = [-sum(ws[t] * jac[i][t] * r[t] for t in range(len(ys))) for i in range(9)]
        p = [x + y for x, y in zip(p, solve(a, b))]
    return p


def bias_std(p, ys):
    r, jac = jacobian(p, ys)
    a = [[sum(jac[i][t] * jac[j][t] for t in range(len(ys))) for j in range(9)] for i in range(9)]
    s2 = sum(x * x for x in r) / (len(ys) - 9)
    return [math.sqrt(s2 * solve(a, [1.0 if i == j else 0.0 for i in range(9)])[j]) for j in (6, 7, 8)]


def rms(v):
    return math.sqrt(sum(x * x for x in v) / len(v))


def main():
    ap = argparse.ArgumentParser()
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--data", default=os.path.join(here, "..", "..", "shared", "data", "array", "mimu4444"))
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    st = {e: pose_stats(m.write_session(a.data, e, os.path.join(a.work, "exp_%d_self.csv" % e))) for e in (1, 2)}
    worst = {}
    for i in range(8):
        ys = {e: [p[0][3 * i:3 * i + 3] for p in st[e]] for e in (1, 2)}
        f1, f2, fu = fit(ys[1]), fit(ys[2]), fit(ys[1] + ys[2])
        print("chip %d: own fits %.3f (exp 1) %.3f (exp 2); exp 1's on exp 2 %.3f, exp 2's on exp 1 %.3f; both "
              "experiments' fit %.3f (exp 1) %.3f (exp 2) mg; bias exp 1 - exp 2 (chip axes) %s mg, std %s / %s mg" % (
                  i + 1, rms(resid(f1, ys[1])) * MG, rms(resid(f2, ys[2])) * MG, rms(resid(f1, ys[2])) * MG,
                  rms(resid(f2, ys[1])) * MG, rms(resid(fu, ys[1])) * MG, rms(resid(fu, ys[2])) * MG,
                  " ".join("%+.2f" % ((f1[6 + j] - f2[6 + j]) * MG) for j in range(3)),
                  " ".join("%.2f" % (x * MG) for x in bias_std(f1, ys[1])),
                  " ".join("%.2f" % (x * MG) for x in bias_std(f2, ys[2]))))
        for name in ("noise-weighted", "outliers dropped"):
            fits = {}
            for e in (1, 2):
                if name == "noise-weighted":
                    fits[e] = fit(ys[e], [1.0 / max(sum(p[1][3 * i:3 * i + 3]) / p[2], 1e-30) for p in st[e]])
                else:
                    r = resid(fit(ys[e]), ys[e])
                    keep = [k for k in range(len(r)) if abs(r[k]) <= 2.5 * rms(r)]
                    fits[e] = fit([ys[e][k] for k in keep])
            w = worst.setdefault(name, [[], []])
            w[0].append(rms(resid(fits[1], ys[2])) * MG)
            w[1].append(rms(resid(fits[2], ys[1])) * MG)
    for name, (a12, a21) in worst.items():
        print("%s: exp 1 -> exp 2 %s (worst %.3f); exp 2 -> exp 1 %s (worst %.3f) mg" % (
            name, " ".join("%.3f" % x for x in a12), max(a12), " ".join("%.3f" % x for x in a21), max(a21)))


if __name__ == "__main__":
    main()
