"""Benchmark: the crossings of the README's sparse diagram against the diagram itself.

``string.fd_family(N)`` (default N = 2000), d = 0.1, k = 0.5: the 10 branches nearest 5i
tracked to 101 speeds in [0, 0.5] (``method="track"``), then ``cd.crossings``. Prints both
times, measured in the same run, each the faster of three, and their ratio (the target: the
crossings cost no more than the diagram), the number of crossings, and how many branch evaluations between points the
tracker's corrector did and how many fell back to Newton on the eigenpair system. With
``--newton`` the crossings are located again (same root search) with every evaluation by that
Newton, the evaluator used before, and the two lists compared: same pairs and kinds, the
values within that Newton's accuracy (it stops at a residual relative to the 4000-sized
eigenpair system's norm: at N = 2000 its decay rates are up to 1.2e-7 off against
shift-invert ARPACK at tol 1e-15, the corrector's within its residual tolerance, the
differences at the crossings 4e-9 off at most; over slopes of 0.08, up to 1.5e-6 in the
speed).
Run: ``python benchmarks/campbell_crossings_fd.py [N] [--newton]``.
"""

from __future__ import annotations

import sys
import time

import numpy as np

import pathfollow as pf
from pathfollow.campbell import CampbellDiagram
from problems import string

FIXED = {"d": 0.1, "k": 0.5}

tracking = sys.modules["pathfollow.tracking"]  # (the package's name "campbell" is the function)


def counted(calls: list[int]):
    """Wrap the corrector's ``__call__`` to count its successes and failures (restored by the caller)."""
    original = tracking.EigenpairCorrector.__call__

    def call(self, *args):
        got = original(self, *args)
        calls[got is None] += 1
        return got

    tracking.EigenpairCorrector.__call__ = call
    return original


def main(N: int = 2000, newton: bool = False, repeats: int = 3) -> None:
    fam = string.fd_family(N)
    t_diagram = np.inf
    for _ in range(repeats):  # (each time from scratch; the faster run: a single one can read 10-30% slow here)
        t0 = time.perf_counter()
        cd = pf.campbell(
            fam, "Omega", (0, 0.5), fixed=FIXED, k=10, shift=5j, p_eval=np.linspace(0, 0.5, 101), progress=False
        )
        t_diagram = min(t_diagram, time.perf_counter() - t0)
    t_crossings = np.inf
    for _ in range(repeats):  # a fresh diagram of the same branches: no corrector, coefficients or crossings kept
        fresh = CampbellDiagram(fam, "Omega", cd.span, cd.fixed, cd.branches)
        calls = [0, 0]
        original = counted(calls)
        try:
            t0 = time.perf_counter()
            crossings = fresh.crossings
            t_crossings = min(t_crossings, time.perf_counter() - t0)
        finally:
            tracking.EigenpairCorrector.__call__ = original
    print(f"string.fd_family({N}): 10 branches near 5i, 101 speeds in [0, 0.5], d = 0.1, k = 0.5 ({cd.status})")
    print(
        f"diagram {t_diagram:.2f} s, crossings {t_crossings:.2f} s, crossings / diagram {t_crossings / t_diagram:.3f}"
    )
    print(
        f"{len(crossings)} crossings; branch evaluations: {calls[0]} by the corrector, {calls[1]} fell back to Newton"
    )
    if newton:
        slow = CampbellDiagram(fam, "Omega", cd.span, cd.fixed, cd.branches)
        slow._fast = None  # every evaluation by Newton on the eigenpair system
        t0 = time.perf_counter()
        reference = slow.crossings
        t_newton = time.perf_counter() - t0
        same = len(reference) == len(crossings) and all(
            (a.kind, a.branches) == (b.kind, b.branches) for a, b in zip(crossings, reference)
        )
        dp = max((abs(a.p - b.p) for a, b in zip(crossings, reference)), default=0.0)
        print(
            f"Newton everywhere: {t_newton:.2f} s ({t_newton / t_crossings:.1f}x); same list {same}, max |dp| {dp:.2e}"
        )


if __name__ == "__main__":
    numbers = [a for a in sys.argv[1:] if not a.startswith("--")]
    main(int(numbers[0]) if numbers else 2000, newton="--newton" in sys.argv)
