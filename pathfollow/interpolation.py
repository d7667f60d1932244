"""A branch between its points: Lagrange interpolation through the points nearest a value, its own and exact
ones evaluated since (a root search's iterates). It predicts the corrector's start there
(:meth:`pathfollow.CampbellDiagram.eigenpair`) and models the branches in the crossing search
(:mod:`pathfollow.crossings`)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .eigenbranch import EigenBranch

__all__ = ["interval", "nearest_points", "prediction"]

Point = tuple[float, complex, np.ndarray]


def interval(br: EigenBranch, p: float) -> tuple[int, float]:
    """``(j, w)``: ``p`` lies between the branch's points ``j - 1`` and ``j``, at the fraction ``w`` (either order
    of ``br.p``)."""
    ps, n = br.p, len(br.p)
    j = int(np.searchsorted(ps, p)) if ps[-1] >= ps[0] else n - int(np.searchsorted(ps[::-1], p, side="right"))
    j = min(max(j, 1), n - 1)
    return j, float((p - ps[j - 1]) / (ps[j] - ps[j - 1]))


def nearest_points(br: EigenBranch, p: float, known: Sequence[Point] = ()) -> list[Point] | None:
    """The (up to) four points ``(q, lam, u)`` nearest ``p`` among the branch's own ``j - 2 .. j + 1`` (``p``
    between its points ``j - 1`` and ``j``) and the exact ones ``known`` (phase-aligned with the branch), for
    interpolating it at ``p``. Left out: those an EP of the branch separates from ``p``, and those much closer to a
    chosen one than to ``p`` (a root search's last iterates, seen from afar, would extrapolate their noise).
    None when an EP lies on that interval itself (near it the branch follows a square-root law, not a
    polynomial)."""
    j = interval(br, p)[0]
    eps = [ep.p for ep in br.exceptional_points]
    lo, hi = sorted((float(br.p[j - 1]), float(br.p[j])))
    if any(lo <= e <= hi for e in eps):
        return None
    points = [
        (float(br.p[k]), br.eigenvalue[k], br.eigenvector[k]) for k in range(max(0, j - 2), min(len(br.p), j + 2))
    ]
    points += [(float(q), lam, u) for q, lam, u in known]
    chosen: list[Point] = []
    for x, lam, u in sorted(points, key=lambda point: abs(point[0] - p)):
        if (
            len(chosen) < 4
            and all(abs(x - c[0]) > 0.1 * abs(x - p) for c in chosen)
            and not any(min(p, x) <= e <= max(p, x) for e in eps)
        ):
            chosen.append((x, lam, u))
    return chosen


def prediction(br: EigenBranch, p: float, known: Sequence[Point] = ()) -> tuple[complex, np.ndarray] | None:
    """The eigenpair of ``br`` at ``p`` by Lagrange interpolation through :func:`nearest_points` (the eigenvector
    not normalised); None when an EP lies on the interval of the branch's points holding ``p``."""
    chosen = nearest_points(br, p, known)
    if chosen is None:
        return None
    nodes = [c[0] for c in chosen]
    weights = [
        math.prod((p - nodes[m]) / (nodes[k] - nodes[m]) for m in range(len(nodes)) if m != k)
        for k in range(len(nodes))
    ]
    # sums of scaled vectors, not a matrix product: a BLAS call this small costs more in waking its threads
    u = weights[0] * chosen[0][2]
    for w, c in zip(weights[1:], chosen[1:]):
        u = u + w * c[2]
    return complex(sum(w * c[1] for w, c in zip(weights, chosen))), u
