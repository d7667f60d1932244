"""Eigenvalue branches of small dense polynomial families at given parameter values, by
predictor-corrector tracking: the corrector is a full eigensolve at each value, the
predictor the first-order Taylor step ``lam + dp dlam/dp`` from left and right eigenvectors.

Consecutive values are matched by the Hungarian method on the distance to the predicted
eigenvalues plus ``1 - MAC``; a match that is not clear-cut (second-best cost within a
factor of the best) is refined by inserting midpoints, so identity is decided where the
prediction is accurate. Refinement stops where halving the step no longer sharpens the
match: near an exceptional point, where two eigenvectors are nearly parallel and identity
is a convention. Values on a multiple eigenvalue get the eigenvector basis that continues
smoothly. Cost: about one eigensolve per value.
"""

from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment

from .eigenbranch import _clusters, degenerate_slopes

__all__ = ["sweep_dense"]


class _Spectrum:
    """All eigenpairs of ``L(lam; p)`` at one value of ``p``; ``slope`` (``dlam/dp``) when asked for."""

    def __init__(self, family, param: str, values: Mapping[str, float], p: float, slopes: bool, tol: float = 1e-7) -> None:
        at = {**values, param: p}
        mats = [A.toarray() if hasattr(A, "toarray") else np.asarray(A) for A in family.matrices(at)]
        n, d = family.n, family.degree
        A = np.zeros((d * n, d * n), dtype=complex)
        A[: (d - 1) * n, n:] = np.eye((d - 1) * n)
        for j in range(d):
            A[(d - 1) * n :, j * n : (j + 1) * n] = -mats[j]
        B = None
        if not np.array_equal(mats[d], np.eye(n)):  # not monic: a generalised eigenproblem
            B = np.eye(d * n, dtype=complex)
            B[(d - 1) * n :, (d - 1) * n :] = mats[d]
        if slopes:
            lam, left, right = sla.eig(A, B, left=True, right=True, check_finite=False)
        else:
            lam, right = sla.eig(A, B, check_finite=False)
        U = right[:n] / np.linalg.norm(right[:n], axis=0)
        self.p, self.lam, self.U, self.slope = p, lam, U, None
        if slopes:
            V = left[(d - 1) * n :]
            derivs = [family.coefficients[j].derivative(param, at) for j in range(d + 1)]
            derivs = [np.zeros((n, n)) if D is None else (D.toarray() if hasattr(D, "toarray") else D) for D in derivs]
            powers = lam[None, :] ** np.arange(d + 1)[:, None]
            vLpu = sum(powers[j] * np.einsum("in,ij,jn->n", V.conj(), derivs[j], U) for j in range(d + 1))
            vLlu = sum(j * powers[j - 1] * np.einsum("in,ij,jn->n", V.conj(), mats[j], U) for j in range(1, d + 1))
            with np.errstate(all="ignore"):
                self.slope = np.where(np.abs(vLlu) > 1e-14, -vLpu / vLlu, 0.0)
        for cluster in _clusters(lam, tol):  # a multiple eigenvalue: the basis (and slopes) that continue smoothly
            pairs = degenerate_slopes(family, param, at, complex(np.mean(lam[cluster])))
            for idx, (u, slope) in zip(cluster, pairs):
                U[:, idx] = u / np.linalg.norm(u)
                if self.slope is not None:
                    self.slope[idx] = slope

    def take(self, cols: np.ndarray) -> None:
        self.lam, self.U = self.lam[cols], self.U[:, cols]
        if self.slope is not None:
            self.slope = self.slope[cols]


def _match(predicted: np.ndarray, a: _Spectrum, b: _Spectrum) -> tuple[np.ndarray, float]:
    """Assignment of ``b``'s eigenpairs to the predicted eigenvalues of ``a``'s branches, and its
    ambiguity: the largest ratio of a branch's assigned cost to its second-best one."""
    scale = max(1.0, np.max(np.abs(a.lam)))
    cost = np.abs(predicted[:, None] - b.lam[None, :]) / scale + (1 - np.abs(a.U.conj().T @ b.U) ** 2)
    rows, cols = linear_sum_assignment(cost)
    if cost.shape[1] < 2:
        return cols, 0.0
    second = np.partition(cost, 1, axis=1)[rows, 1]
    return cols, float(np.max(cost[rows, cols] / np.maximum(second, 1e-300)))


def sweep_dense(family, param: str, values: Mapping[str, float], p_eval: Sequence[float], max_depth: int = 12,
                margin: float = 2.0):
    """Eigenvalues ``(len(p_eval), N)`` and unit eigenvectors ``(len(p_eval), n, N)``, columns in branch
    order, the start sorted by ``(Im, Re)``.

    The prediction is the first-order Taylor step at the start and the secant through the
    two previous values afterwards (both second-order accurate). A match is clear-cut when
    every branch's second-best cost is at least ``margin`` times its assigned one.
    """
    p_eval = np.asarray(p_eval, dtype=float)
    first = _Spectrum(family, param, values, p_eval[0], slopes=True)
    first.take(np.lexsort((first.lam.real, first.lam.imag)))
    out = [first]

    def advance(prev: _Spectrum | None, a: _Spectrum, b: _Spectrum, depth: int, parent: float) -> _Spectrum:
        if prev is not None:
            predicted = a.lam + (a.lam - prev.lam) * (b.p - a.p) / (a.p - prev.p)
        else:
            if a.slope is None:
                a = _with_slopes(family, param, values, a)
            predicted = a.lam + (b.p - a.p) * a.slope
        cols, ambiguity = _match(predicted, a, b)
        # refine while halving sharpens the match (second-order prediction: the ratio drops ~4x per halving)
        if ambiguity * margin > 1 and depth < max_depth and ambiguity < 0.8 * parent:
            mid = advance(prev, a, _Spectrum(family, param, values, (a.p + b.p) / 2, slopes=False), depth + 1, ambiguity)
            return advance(a, mid, b, depth + 1, ambiguity)
        b.take(cols)
        return b

    for k, p in enumerate(p_eval[1:]):
        b = _Spectrum(family, param, values, p, slopes=False)
        out.append(advance(out[-2] if k > 0 else None, out[-1], b, 0, np.inf))
    return np.array([s.lam for s in out]), np.array([s.U for s in out])


def _with_slopes(family, param, values, a: _Spectrum) -> _Spectrum:
    """``a`` with slopes, its branch order kept (matched by eigenvalue and eigenvector)."""
    b = _Spectrum(family, param, values, a.p, slopes=True)
    cost = np.abs(a.lam[:, None] - b.lam[None, :]) + (1 - np.abs(a.U.conj().T @ b.U) ** 2)
    b.take(linear_sum_assignment(cost)[1])
    return b
