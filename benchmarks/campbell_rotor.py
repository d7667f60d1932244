"""Benchmark: the Fig. 1 rotor (kappa = 0.2, delta = 0.1, nu = 0.2) over Omega in [0, 8].

Baseline (measured in the same run): numpy ``eig`` of the companion matrix at every output
speed, consecutive speeds matched by the Hungarian method on eigenvalue distance plus
(1 - MAC). Both are compared with a reference sweep at 8001 speeds (matched the same way);
a *jump* is an output point whose eigenvalue belongs to another reference track than the
branch's previous point, away from the exceptional points where identity is a convention.
Run: ``python benchmarks/campbell_rotor.py``.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.linalg as sla
from baselines import hungarian_sweep

import pathfollow as pf
from problems import rotor6


def sweep(fam, grid, fixed):
    """Baseline: eig of the companion matrix at every speed plus Hungarian matching."""
    base = fam.resolve(fixed, free=("Omega",))

    def solve(Omega):
        K, C, M = fam.matrices({**base, "Omega": Omega})
        n = M.shape[0]
        lam, Z = sla.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]]))
        return lam, Z[:n]

    return hungarian_sweep(solve, grid)


def jumps(values: np.ndarray, grid: np.ndarray, reference: np.ndarray, fine: np.ndarray, eps_p) -> int:
    """Count track changes of each branch (columns of values) against the reference, away from EPs."""
    idx = np.searchsorted(fine, grid)
    count = 0
    for i in range(values.shape[1]):
        track = [int(np.argmin(np.abs(reference[k] - values[j, i]))) for j, k in enumerate(idx)]
        for j in range(1, len(track)):
            near_ep = any(grid[j - 1] - 1e-9 <= q <= grid[j] + 1e-9 for q in eps_p)
            count += track[j] != track[j - 1] and not near_ep
    return count


def main() -> None:
    fam, fixed = rotor6.family(), rotor6.FIG1
    fine = np.linspace(0.0, 8.0, 8001)
    reference = sweep(fam, fine, fixed)
    print("Fig. 1 rotor, Omega in [0, 8], 12 branches")
    for m in (400, 100):
        grid = np.array([fine[np.argmin(np.abs(fine - g))] for g in np.linspace(0, 8, m)])
        t0 = time.perf_counter()
        base = sweep(fam, grid, fixed)
        t_base = time.perf_counter() - t0
        results = {}
        for method in ("arclength", "eig"):
            t0 = time.perf_counter()
            cd = pf.campbell(fam, "Omega", (0.0, 8.0), fixed=fixed, p_eval=grid, method=method)
            results[method] = (time.perf_counter() - t0, np.array([b.eigenvalue for b in cd.branches]).T, cd)
        eps_p = sorted({round(e.p, 10) for b in results["arclength"][2].branches for e in b.exceptional_points})
        print(f"{m} output speeds: baseline (eig + Hungarian) {t_base:.3f} s, jumps {jumps(base, grid, reference, fine, eps_p)}"
              f" (and {jumps(base, grid, reference, fine, [])} counting those at EPs)")
        for method, (t, values, _) in results.items():
            print(f"  pathfollow method={method!r}: {t:.3f} s, ratio {t / t_base:.2f}, jumps {jumps(values, grid, reference, fine, eps_p)}")


if __name__ == "__main__":
    main()
