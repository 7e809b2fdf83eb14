#!/usr/bin/env python3
"""The disk-drive population workload in scipy, as fast as we could write it: batched
scipy.signal.lfilter, every td of the sweep and both architectures in one call per member
(--form folded, the default), or one call per member and input over DESIGN's horizon
rule (--form direct, the form a python-control user would write first).

Workload (the same as `seekbench --batch disk-drive --population --members N`):
the paper's disk drive (presets/disk-drive.ron), ZPETC plant inverse (PI) and closed-loop
inverse (CLI), N members whose 90 Hz pivot mode is drawn from 40-140 Hz (numerator and
gain kept), 29 values of td from 8 to 1 normalized units, the settle time of every
(member, td, architecture) (direct: over DESIGN's horizon rule; folded: over a fixed
400-sample horizon, which is no proof, so every member's minimum is checked against
seekbench's), and a JSON document of the results.

The members are read from seekbench's own population JSON (--members-from FILE), so
that both programs judge the same drives; the script then checks every member's minimum
settle time against seekbench's and reports the mismatches. Without --members-from it
draws its own (numpy) members: the same workload, other drives.

    python3 benches/scipy_population.py --members-from pop.json --out scipy.json

prints `members`, `seeks`, `seconds` (the whole computation after reading the members,
JSON writing included) and `seeks_per_second`.
"""

import argparse
import json
import math
import sys
import time

import numpy as np
from scipy.signal import lfilter

FS = 15000.0
T = 1.0 / FS
UNIT = 4.0  # samples per normalized unit
BAND = 0.05
BAND_EDGE_TOL = 1e-9
DISTANCE = 1.0
TDS = [8.0 - 0.25 * i for i in range(29)]  # 8 .. 1
HORIZON_CAP = 20000
# The folded form's fixed horizon: on this workload its settle times equal those over
# DESIGN's horizon rule (the mismatch count the script prints checks every member).
FOLDED_HORIZON = 400


def mode_den(hz, zeta):
    """1 - 2 r cos(wd T) q + r^2 q^2 for the pole pair of a mode (z = exp(sT))."""
    w = 2 * math.pi * hz
    s = complex(-zeta * w, w * math.sqrt(1 - zeta * zeta))
    z = np.exp(s * T)
    return np.real(np.poly([z, np.conj(z)]))


def corners(gain, integrator, zeros_hz, poles_hz):
    num = np.array([gain])
    for f in zeros_hz:
        num = np.convolve(num, [1.0, -math.exp(-2 * math.pi * f * T)])
    den = np.array([1.0])
    if integrator:
        den = np.convolve(den, [1.0, -1.0])
    for f in poles_hz:
        den = np.convolve(den, [1.0, -math.exp(-2 * math.pi * f * T)])
    return num, den


# Nominal plant Po = q^2 b0 Bu(q) / (A1(q) A2(q)), Bu = (1 - z q)(1 - conj(z) q).
ZERO = complex(-0.911, 0.556)
BU = np.real(np.poly([ZERO, np.conj(ZERO)]))  # ascending in q: 1, -2 Re z, |z|^2
A2 = mode_den(5000.0, 0.10)
A_NOM = np.convolve(mode_den(90.0, 0.30), A2)
B0 = np.sum(A_NOM) / np.sum(BU)  # unit DC gain
DELAY = 2
N_UNINV = 2
CN, CD = corners(277.7, True, [60.0, 693.1, 693.1], [4272.0, 4272.0])


def shift(p, k):
    return np.concatenate([np.zeros(k), p])


def add(a, b):
    n = max(len(a), len(b))
    return np.pad(a, (0, n - len(a))) + np.pad(b, (0, n - len(b)))


def bang_bang(td_units, n):
    s_star = 1.0 - math.sqrt(BAND / 2.0)
    tm = td_units * UNIT / s_star
    s = np.arange(n) / tm
    f = np.where(s <= 0.5, 2 * s * s, 1 - 2 * (1 - s) ** 2)
    return DISTANCE * np.where(s >= 1.0, 1.0, f)


def feedforward(n):
    """r and u_ff of PI and CLI for every td: (29, n) arrays, the nominal's (once)."""
    yd = np.stack([bang_bang(td, n) for td in TDS])
    bu_star = BU[::-1]
    bu1 = np.sum(BU)
    preview = N_UNINV + DELAY
    # PI: u_ff = A Bu* / (b0 Bu(1)^2) yd, r = q^(n+d) yd.
    u_pi = lfilter(np.convolve(A_NOM, bu_star) / (B0 * bu1 * bu1), [1.0], yd, axis=1)
    r_pi = np.concatenate([np.zeros((len(TDS), preview)), yd[:, :-preview]], axis=1)
    # CLI: r = Acl Bu* / (b0 CN Bu(1)^2) yd, Acl = A CD + q^d b0 Bu CN.
    acl = add(np.convolve(A_NOM, CD), shift(B0 * np.convolve(BU, CN), DELAY))
    r_cli = lfilter(np.convolve(acl, bu_star) / (B0 * bu1 * bu1), CN, yd, axis=1)
    return (r_pi, u_pi), (r_cli, np.zeros_like(r_cli)), CN


def settle(y):
    """Settle sample of each row: one past the last sample outside the band; -1 never."""
    outside = np.abs(y - DISTANCE) > BAND * abs(DISTANCE) * (1 + BAND_EDGE_TOL)
    n = y.shape[1]
    last = n - 1 - np.argmax(outside[:, ::-1], axis=1)
    ts = np.where(outside.any(axis=1), last + 1, 0)
    return np.where(ts >= n, -1, ts)


def member_loop(hz):
    a = np.convolve(mode_den(hz, 0.30), A2)
    b = shift(B0 * BU, DELAY)
    acl = add(np.convolve(a, CD), np.convolve(b, CN))
    return np.convolve(b, CN), np.convolve(b, CD), acl


def horizon(acl, ff_poles):
    rho = max(np.max(np.abs(np.roots(acl))), ff_poles)
    k = math.ceil(math.log(1e-10) / math.log(rho))
    longest = math.ceil(TDS[0] * UNIT / (1.0 - math.sqrt(BAND / 2.0)))
    return min(longest + N_UNINV + DELAY + 2 * N_UNINV + DELAY + k, HORIZON_CAP)


def run(hzs):
    # The feedforward filters' slowest pole: CLI's 1/CN (the compensator's zeros).
    ff_poles = np.max(np.abs(np.roots(CN)))
    n_max = HORIZON_CAP
    horizons = [horizon(member_loop(hz)[2], ff_poles) for hz in hzs]
    n_max = max(horizons)
    (r_pi, u_pi), (r_cli, u_cli), _ = feedforward(n_max)
    out = []
    for hz, n in zip(hzs, horizons):
        b_r, b_u, acl = member_loop(hz)
        y_pi = lfilter(b_r, acl, r_pi[:, :n], axis=1) + lfilter(b_u, acl, u_pi[:, :n], axis=1)
        y_cli = lfilter(b_r, acl, r_cli[:, :n], axis=1)
        out.append({"pi": settle(y_pi).tolist(), "cli": settle(y_cli).tolist()})
    return out


def folded_numerators():
    """The member-independent numerators of y/yd, PI and CLI, folded into one polynomial
    each (the members vary only the pivot mode's poles; the numerator and gain are kept):

        PI:  y = [b q^(n+d) CN + b CD F_pi] / acl · yd      (F_pi the FIR Po†)
        CLI: y = b CN R / (acl CN) · yd = b R / acl · yd     (R = Acl_o Bu* / (b0 Bu(1)^2))

    CLI's 1/CN cancels against the loop's CN exactly, so its slow integrator-zero pole
    never enters the recursion."""
    bu_star = BU[::-1]
    bu1 = np.sum(BU)
    preview = N_UNINV + DELAY
    b = shift(B0 * BU, DELAY)
    f_pi = np.convolve(A_NOM, bu_star) / (B0 * bu1 * bu1)
    n_pi = add(shift(np.convolve(b, CN), preview), np.convolve(np.convolve(b, CD), f_pi))
    acl_o = add(np.convolve(A_NOM, CD), shift(B0 * np.convolve(BU, CN), DELAY))
    n_cli = np.convolve(b, np.convolve(acl_o, bu_star) / (B0 * bu1 * bu1))
    return n_pi, n_cli


def run_folded(hzs, n=FOLDED_HORIZON):
    """The fastest form: every td's yd through both folded numerators once (FIR, shared
    by all members), then one lfilter per member over all 58 rows with the member's
    closed-loop denominator; a fixed horizon; the settle scan vectorized over rows."""
    yd = np.stack([bang_bang(td, n) for td in TDS])
    n_pi, n_cli = folded_numerators()
    x = np.concatenate([lfilter(n_pi, [1.0], yd, axis=1), lfilter(n_cli, [1.0], yd, axis=1)])
    rows = len(TDS)
    # acl = A CD + q^d b0 Bu CN: only A (the pivot mode's poles) changes per member.
    a2_cd = np.convolve(A2, CD)
    b_cn = np.convolve(shift(B0 * BU, DELAY), CN)
    acl = np.zeros(max(len(a2_cd) + 2, len(b_cn)))
    wd = 2 * math.pi * math.sqrt(1 - 0.30 * 0.30) * T
    out = []
    for hz in hzs:
        # The pivot mode's 1 − 2 r cos(ωd T) q + r² q², written out.
        r = math.exp(-0.30 * 2 * math.pi * hz * T)
        c1, c2 = -2 * r * math.cos(wd * hz), r * r
        acl[:] = 0.0
        acl[: len(b_cn)] = b_cn
        acl[: len(a2_cd)] += a2_cd
        acl[1 : len(a2_cd) + 1] += c1 * a2_cd
        acl[2 : len(a2_cd) + 2] += c2 * a2_cd
        ta = settle(lfilter([1.0], acl, x, axis=1))
        out.append({"pi": ta[:rows].tolist(), "cli": ta[rows:].tolist()})
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--members-from", help="seekbench --population --format json output")
    ap.add_argument("--members", type=int, default=10000)
    ap.add_argument("--out", default="/dev/null")
    ap.add_argument(
        "--form",
        choices=["folded", "direct"],
        default="folded",
        help="folded: the fastest form (default); direct: one lfilter per member and input"
        " over the horizon rule",
    )
    args = ap.parse_args()
    expected = None
    if args.members_from:
        doc = json.load(open(args.members_from))
        members = doc["presets"][0]["population"]["members"]
        hzs = [dict((k, v) for k, v in m["params"])["mode0.hz"] for m in members]
        expected = [m["min_samples"] for m in members]
    else:
        hzs = list(np.random.default_rng(2006).uniform(40.0, 140.0, args.members))
    t0 = time.perf_counter()
    results = run_folded(hzs) if args.form == "folded" else run(hzs)
    with open(args.out, "w") as f:
        json.dump({"members": [{"hz": h, "ta_samples": r} for h, r in zip(hzs, results)]}, f)
    seconds = time.perf_counter() - t0
    seeks = len(hzs) * len(TDS) * 2
    report = {
        "form": args.form,
        "members": len(hzs),
        "seeks": seeks,
        "seconds": round(seconds, 4),
        "seeks_per_second": round(seeks / seconds),
    }
    if expected is not None:
        mismatches = 0
        for r, e in zip(results, expected):
            for j, arch in enumerate(("pi", "cli")):
                settled = [t for t in r[arch] if t >= 0]
                mine = min(settled) if settled else None
                mismatches += mine != e[j]
        report["minimum_ta_mismatches"] = mismatches
    json.dump(report, sys.stdout)
    print()


if __name__ == "__main__":
    main()
