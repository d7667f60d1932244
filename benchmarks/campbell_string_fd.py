"""Benchmark: the 10 branches of ``string.fd_family(N)`` nearest a frequency over 100 speeds.

pathfollow: ``campbell(..., k=10, shift=5j, method="track")``. Baseline (same run): ARPACK
shift-invert (``scipy.sparse.linalg.eigs`` on the complex companion pencil, ``sigma`` at the
frequency) at every speed, matched speed to speed by the Hungarian method. Prints both
times, their ratio, pathfollow's identity errors (two branches on one eigenvalue) and the
baseline's (its column following a pathfollow branch changes). With ``--verify`` both are
also compared with an independent reference: ARPACK at 1981 speeds (20 per output speed),
matched by the Hungarian method (about 10 min at N = 4000); each method's identity changes
against it are counted. At small N this is tested against fine dense sweeps
(``tests/test_tracking.py``).
Run: ``python benchmarks/campbell_string_fd.py [N] [--verify]`` (default N = 4000).
"""

from __future__ import annotations

import sys
import time

import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from baselines import hungarian_sweep
from scipy.optimize import linear_sum_assignment

import pathfollow as pf
from problems import string

FIXED = {"d": 0.1, "k": 0.5}
SHIFT = 5.0j


def arpack_sweep(fam, grid, k=10):
    """Baseline: ARPACK shift-invert on the companion pencil at every speed plus Hungarian matching."""

    def solve(Omega):
        K, C, M = fam.matrices(fam.resolve({**FIXED, "Omega": Omega}))
        n = M.shape[0]
        A = sp.bmat(
            [[None, sp.identity(n)], [-K, -C]], format="csc", dtype=complex
        )  # complex: only eigenvalues near SHIFT
        B = sp.bmat([[sp.identity(n), None], [None, M]], format="csc", dtype=complex)
        lam, Z = spla.eigs(A, k=k, M=B, sigma=SHIFT)
        return lam, Z[:n]

    return hungarian_sweep(solve, grid)


def track_changes(tracks: np.ndarray, reference: np.ndarray) -> int:
    """How often a column of ``tracks`` moves to another column of ``reference`` (nearest eigenvalue)."""
    nearest = np.argmin(np.abs(tracks[:, :, None] - reference[:, None, :]), axis=2)
    return int(np.sum(nearest[1:] != nearest[:-1]))


def main(N: int = 4000, verify: bool = False) -> None:
    fam = string.fd_family(N)
    grid = np.linspace(0.0, 0.5, 100)
    t0 = time.perf_counter()
    base = arpack_sweep(fam, grid)
    t_base = time.perf_counter() - t0
    t0 = time.perf_counter()
    cd = pf.campbell(
        fam, "Omega", (0.0, 0.5), fixed=FIXED, k=10, shift=SHIFT, p_eval=grid, method="track", progress=False
    )
    t_ours = time.perf_counter() - t0
    ours = np.array([b.eigenvalue for b in cd.branches]).T
    tol = 1e-6 * abs(SHIFT)
    # identity errors of ours: two branches on one eigenvalue at a speed (a jump lands on a neighbour)
    shared = sum(int(np.sum(np.abs(row[:, None] - row[None, :]) < tol) - len(row)) // 2 for row in ours)
    # the baseline's: where both hold a branch's eigenvalue, the ARPACK column following it must not change
    col = linear_sum_assignment(np.abs(ours[0][:, None] - base[0][None, :]))[1]
    switches = 0
    for i, c in enumerate(col):
        for k in range(1, len(grid)):
            hits = np.flatnonzero(np.abs(base[k] - ours[k, i]) < tol)
            if hits.size and hits[0] != c:
                switches, c = switches + 1, hits[0]
    print(f"string.fd_family({N}): 10 branches near {SHIFT}, 100 speeds in [0, 0.5], d = 0.1, k = 0.5")
    print(f"ARPACK + matching {t_base:.2f} s, pathfollow {t_ours:.2f} s, speed-up {t_base / t_ours:.2f}x")
    print(
        f"pathfollow: {shared} points with two branches on one eigenvalue; branches completed "
        f"{sum(b.status == 'completed' for b in cd.branches)} of {len(cd.branches)}"
    )
    print(f"baseline: {switches} column switches along pathfollow's branches (identity errors of eigs + matching)")
    if verify:
        fine = np.linspace(0.0, 0.5, 20 * (len(grid) - 1) + 1)
        reference = arpack_sweep(fam, fine, k=24)[::20]
        print(
            f"identity changes against ARPACK at {len(fine)} speeds, matched: pathfollow "
            f"{track_changes(ours, reference)}, baseline {track_changes(base, reference)}"
        )


if __name__ == "__main__":
    numbers = [a for a in sys.argv[1:] if a != "--verify"]
    main(int(numbers[0]) if numbers else 4000, verify="--verify" in sys.argv)
