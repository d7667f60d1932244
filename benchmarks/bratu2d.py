"""Benchmark: 2-D Bratu on an n-by-n grid (n = 64: 4096 unknowns, sparse) continued around its fold.

Prints accepted points per second, factorisations per accepted point, and the time per
accepted point as a ratio to one sparse LU of the Jacobian ``F_u`` measured in the same run
(the floor for a Newton-based method). Run: ``python benchmarks/bratu2d.py [n]``.
"""

from __future__ import annotations

import sys
import time

import numpy as np
import scipy.sparse.linalg as spla

import pathfollow as pf
from problems.bratu import bratu


def _median_lu_time(A, ordering: str, repeats: int = 15) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        spla.splu(A, permc_spec=ordering)
        times.append(time.perf_counter() - t)
    return float(np.median(times))


def main(n: int = 64) -> None:
    problem = bratu(n, dim=2)
    t0 = time.perf_counter()
    br = pf.continuation(
        problem.F, problem.x0, 0.0, (0.0, 7.0), jac=problem.jac, ds=0.2, ds_max=1.0, max_steps=60, progress=False
    )
    elapsed = time.perf_counter() - t0
    steps = br.stats["steps"]

    Fu = problem.jac(br.x[len(br) // 2], br.p[len(br) // 2])[0]
    lu_time = min(_median_lu_time(Fu, ordering) for ordering in ("COLAMD", "MMD_AT_PLUS_A"))

    fold = br.points("fold")
    print(f"2-D Bratu, {n} x {n} grid: {problem.size} unknowns, status {br.status!r} ({br.message})")
    print(f"fold at p = {fold[0].p:.12f}" if fold else "no fold found")
    print(f"accepted points          {steps}")
    print(f"points per second        {steps / elapsed:.2f}")
    print(f"factorisations per point {br.stats['factorizations'] / steps:.2f}  (target <= 4)")
    print(f"one sparse LU of F_u     {lu_time * 1e3:.2f} ms (median of 15, best ordering)")
    print(f"time per point / one LU  {elapsed / steps / lu_time:.2f}")


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 64)
