#!/usr/bin/env python3
"""The lift/drag fit of Eq. 21 as a lab would script it with numpy and scipy.

    scipy_lift_drag.py --coeffs C.csv --geometry W.csv [--rho R] [--at C_L0,C_L1,C_D0,C_D1]

The reference `samara sysid wing` is timed against (compare_scipy.sh): the
same model as lib/models/revolving_wing.cc (blade elements + momentum with
swirl and Prandtl tip loss, docs/models.md §1; composite Gauss-Legendre with the
tip-panel substitution and the same converged node count per wing; the
smallest inflow root by the same 1.875-degree scan, then bracketed
refinement), vectorized over every station of every configuration, and
scipy.optimize.minimize(method='Nelder-Mead') with bounds from a generic
start, as the paper fitted it. With --at it only evaluates Eq. 21 there.
Prints one JSON line: C_L0, C_L1, C_D0, C_D1, objective, nfev.
Needs numpy and scipy (not a samara dependency; run it from a venv).
"""
import argparse
import csv
import json
import math
import sys

import numpy as np
from scipy.optimize import minimize

SCAN_STEPS = 48
PHI_MIN = 1e-9
TIP_POWER = 3.0
LOWER = [-1.0, 0.05, 0.0, 0.0]
UPPER = [1.5, 5.0, 2.0, 6.0]


def read_csv(path):
    with open(path, newline="") as f:
        lines = [line for line in f if line.strip() and not line.lstrip().startswith("#")]
    return list(csv.DictReader(lines))


def read_wings(path):
    wings = {}
    for row in read_csv(path):
        r, c = wings.setdefault(row["wing"].strip(), ([], []))
        r.append(float(row["r"]))
        c.append(float(row["chord"]))
    return {name: (np.array(r), np.array(c)) for name, (r, c) in wings.items()}


def quadrature(r_stations, chord_stations, k):
    """Nodes, weights and chords: k Gauss nodes per panel, tip panel substituted."""
    t_nodes, t_weights = np.polynomial.legendre.leggauss(k)
    t = 0.5 * (t_nodes + 1.0)
    rs, ws = [], []
    for p in range(1, len(r_stations)):
        a, b = r_stations[p - 1], r_stations[p]
        if p + 1 == len(r_stations):
            u = 1.0 - t
            x = b - (b - a) * u**TIP_POWER
            dx = TIP_POWER * (b - a) * u ** (TIP_POWER - 1.0)
        else:
            x = a + (b - a) * t
            dx = np.full_like(t, b - a)
        rs.append(x)
        ws.append(0.5 * t_weights * dx)
    r = np.concatenate(rs)
    w = np.concatenate(ws)
    c = np.interp(r, r_stations, chord_stations)
    keep = c > 0.0
    return r[keep], w[keep], c[keep]


def inflow_residual(phi, cl0, cl1, cd0, cd1, chord, r, r_tip, beta):
    alpha = beta - phi
    s = np.sin(phi)
    lift = cl0 + cl1 * np.sin(2.0 * alpha)
    drag = cd0 + cd1 * (1.0 - np.cos(2.0 * alpha))
    eps = (r_tip - r) / (r * s)
    f = (2.0 / math.pi) * np.arccos(np.exp(-eps))
    return chord * (lift * np.cos(phi) - drag * s) - 4.0 * math.pi * r * f * s * s


class Stations:
    """Every station of every configuration, flattened, with its config index."""

    def __init__(self, configs, wings, nodes_per_wing):
        r, w, c, tip, beta, idx = [], [], [], [], [], []
        for i, (wing, b) in enumerate(configs):
            rr, ww, cc = quadrature(*wings[wing], nodes_per_wing[wing])
            r.append(rr)
            w.append(ww)
            c.append(cc)
            tip.append(np.full_like(rr, wings[wing][0][-1]))
            beta.append(np.full_like(rr, b))
            idx.append(np.full(len(rr), i))
        self.r, self.w, self.c = np.concatenate(r), np.concatenate(w), np.concatenate(c)
        self.tip, self.beta = np.concatenate(tip), np.concatenate(beta)
        self.idx = np.concatenate(idx)
        self.n = len(configs)
        grid = np.arange(SCAN_STEPS + 1) * (math.pi / 2.0 / SCAN_STEPS)
        grid[0] = PHI_MIN
        grid[-1] = math.pi / 2.0
        self.grid = grid

    def coefficients(self, theta, rho):
        cl0, cl1, cd0, cd1 = theta
        g = lambda phi, m=slice(None): inflow_residual(
            phi, cl0, cl1, cd0, cd1, self.c[m], self.r[m], self.tip[m], self.beta[m])
        with np.errstate(all="ignore"):
            values = g(self.grid[:, None] * np.ones((1, len(self.r))))  # scan × stations
            loaded = values[0] > 0.0
            below = (values[1:] <= 0.0) & np.isfinite(values[1:])
            has_root = below.any(axis=0)
            first = np.argmax(below, axis=0)
            # A non-finite value before the first sign change leaves the element unloaded.
            bad_before = (np.cumsum(~np.isfinite(values[1:]), axis=0) > 0)[first, np.arange(len(first))]
            loaded &= has_root & ~bad_before
            lo = self.grid[first]
            hi = self.grid[first + 1]
            g_lo = values[first, np.arange(len(first))]
            # Bracketed refinement (Illinois false position, then bisection) to 1e-13 rad.
            for _ in range(200):
                if np.all(hi - lo < 1e-13):
                    break
                g_hi = g(hi)
                mid = 0.5 * (lo + hi)
                g_mid = g(mid)
                left = g_mid > 0.0
                lo = np.where(left, mid, lo)
                hi = np.where(left, hi, mid)
                g_lo = np.where(left, g_mid, g_lo)
            phi = 0.5 * (lo + hi)
            s, co = np.sin(phi), np.cos(phi)
            alpha = self.beta - phi
            lift = cl0 + cl1 * np.sin(2.0 * alpha)
            drag = cd0 + cd1 * (1.0 - np.cos(2.0 * alpha))
            eps = (self.tip - self.r) / (self.r * s)
            f = (2.0 / math.pi) * np.arccos(np.exp(-eps))
            four_pi_r_f = 4.0 * math.pi * self.r * f
            v = four_pi_r_f * self.r * s / (self.c * (lift * s + drag * co) + four_pi_r_f * s * co)
            q = rho * self.c * v * v * self.w
            dct = np.where(loaded, q * (lift * co - drag * s), 0.0)
            dcq = np.where(loaded, q * self.r * (lift * s + drag * co), 0.0)
        return np.bincount(self.idx, dct, self.n), np.bincount(self.idx, dcq, self.n)


def converged_nodes(r_stations, chord_stations, rel_tol=1e-4):
    """Smallest nodes per panel whose doubling changes C_T, C_Q by < rel_tol."""
    probes = [(0.0, 1.5, 0.05, 1.0), (0.2, 1.0, 0.1, 2.0), (-0.1, 2.5, 0.02, 0.6)]
    pitches = [math.radians(d) for d in (1.0, 10.0, 25.0, 40.0, 50.0)]
    wings = {"w": (r_stations, chord_stations)}
    configs = [("w", b) for b in pitches]

    def passes(k):
        a = Stations(configs, wings, {"w": k})
        b = Stations(configs, wings, {"w": 2 * k})
        for probe in probes:
            for x, y in zip(a.coefficients(probe, 1.204), b.coefficients(probe, 1.204)):
                if np.any((np.abs(y) > 0) & (np.abs(x - y) > rel_tol * np.abs(y))):
                    return False
        return True

    good = 2
    while good < 64 and not passes(good):
        good *= 2
    if good >= 64:
        return 64
    bad = good // 2
    if bad < 2:
        return good
    while good - bad > 1:
        mid = (good + bad) // 2
        if passes(mid):
            good = mid
        else:
            bad = mid
    return good


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--coeffs", required=True)
    parser.add_argument("--geometry", required=True)
    parser.add_argument("--rho", type=float, default=1.204)
    parser.add_argument("--at", help="only evaluate Eq. 21 at C_L0,C_L1,C_D0,C_D1")
    args = parser.parse_args()

    wings = read_wings(args.geometry)
    rows = read_csv(args.coeffs)
    configs = [(row["wing"].strip(), math.radians(float(row["beta_deg"]))) for row in rows]
    c_t = np.array([float(row["C_T"]) for row in rows])
    c_q = np.array([float(row["C_Q"]) for row in rows])
    nodes = {name: converged_nodes(*wings[name]) for name in wings}
    stations = Stations(configs, wings, nodes)
    mean_t, mean_q = c_t.mean(), c_q.mean()

    def objective(theta):
        pt, pq = stations.coefficients(theta, args.rho)
        value = float(np.sum(((pt - c_t) / mean_t) ** 2 + ((pq - c_q) / mean_q) ** 2))
        return value if math.isfinite(value) else math.inf

    if args.at:
        theta = [float(x) for x in args.at.split(",")]
        print(json.dumps({"objective": objective(theta)}))
        return 0
    # A generic start (the paper used Nelder-Mead from a start of this kind).
    result = minimize(objective, [0.0, 1.5, 0.1, 1.0], method="Nelder-Mead",
                      bounds=list(zip(LOWER, UPPER)),
                      options={"xatol": 1e-10, "fatol": 1e-14, "maxfev": 20000})
    print(json.dumps({"C_L0": result.x[0], "C_L1": result.x[1], "C_D0": result.x[2],
                      "C_D1": result.x[3], "objective": result.fun, "nfev": result.nfev}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
