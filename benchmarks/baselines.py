"""The hand-written baseline the Campbell benchmarks measure against: eigensolve at every speed, then match."""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from scipy.optimize import linear_sum_assignment


def hungarian_sweep(solve: Callable[[float], tuple[np.ndarray, np.ndarray]], grid) -> np.ndarray:
    """Eigenvalues ``(len(grid), k)`` from ``solve(p) -> (lam, U)``, consecutive speeds matched by the
    Hungarian method on eigenvalue distance plus ``1 - MAC`` of the unit eigenvectors."""
    tracks, previous = [], None
    for p in grid:
        lam, U = solve(p)
        U = U / np.linalg.norm(U, axis=0)
        if previous is not None:
            plam, pU = previous
            cost = np.abs(plam[:, None] - lam[None, :]) + 1 - np.abs(pU.conj().T @ U) ** 2
            col = linear_sum_assignment(cost)[1]
            lam, U = lam[col], U[:, col]
        tracks.append(lam)
        previous = (lam, U)
    return np.array(tracks)


def best_of(f, repeat=5):
    """The fastest of ``repeat`` runs (these machines are noisy) and the last result."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out
