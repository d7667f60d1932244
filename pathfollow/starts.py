"""The eigenpairs a Campbell diagram starts from: every one of a small model, the ``k`` nearest a shift
(ARPACK) or in a frequency window of a large one, the ``n_modes`` lowest by frequency; rigid-body modes
(eigenvalues at 0 of a singular ``K``) left out, multiple eigenvalues given the eigenvectors that continue
smoothly; a nonlinear family's from its guesses, refined.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from .eigenbranch import clusters, degenerate_slopes
from .errors import InvalidInputError, PathfollowError
from .families import Family, PolynomialFamily
from .linalg import companion_pencil, companion_shift_invert

__all__ = ["initial_eigenpairs", "lowest_modes", "has_rigid_body_modes", "without_rigid_body_modes", "smooth_start"]

log = logging.getLogger(__name__)


_DENSE_LIMIT = 200
"""Companion sizes up to which a sparse model's starting eigenpairs are computed dense (ARPACK cannot return them
all)."""


def lowest_modes(family: Family, values: Mapping[str, float], n_modes: int, k_needed: bool):
    """``(window, k, shift, (lam, U))`` selecting the ``n_modes`` lowest positive frequencies at ``values``:
    every eigenvalue of a dense family, else the ones nearest a small negative shift (``K`` may be singular:
    rigid-body modes), more of them until the ``n_modes``-th frequency and a gap above it are in; the
    eigenpairs in the window (computed once, not again by :func:`initial_eigenpairs`)."""
    if not isinstance(family, PolynomialFamily):
        raise InvalidInputError("n_modes needs a polynomial family (its eigenvalues are computed); pass start= instead")
    mats = family.matrices(values)
    scale = np.sqrt(_norm1(mats[0]) / max(_norm1(mats[-1]), 1e-300)) or 1.0  # (a frequency of the model's order)
    shift = -1e-3 * scale
    size = family.degree * family.n
    arpack = family.sparse and size > _DENSE_LIMIT
    k = min(2 * n_modes + 6, size - 2) if arpack else None
    while True:
        lam, U = initial_eigenpairs(family, values, None, k, shift)
        # (a rigid-body mode's double zero splits by rounding into +-sqrt(eps) times the model's frequencies)
        tol = 1e-6 * max(scale, float(np.max(np.abs(lam), initial=0.0)))
        f = np.sort(lam.imag[lam.imag > tol])
        complete = not arpack or k >= size - 2
        if f.size > n_modes or (complete and f.size >= n_modes):
            break
        if complete or k is None:
            raise InvalidInputError(
                f"the model has only {f.size} oscillating modes at the start; n_modes={n_modes} asks for more"
            )
        k = min(2 * k, family.degree * family.n - 2)
    top = f[min(n_modes, f.size) - 1]
    above = f[f > top * (1 + 1e-7)]
    upper = (top + above[0]) / 2 if above.size else 2 * top
    inside = (lam.imag >= tol) & (lam.imag <= upper)
    return (tol, upper), (k if (arpack and k_needed) else None), (shift if arpack else 0.0), (lam[inside], U[:, inside])


def initial_eigenpairs(
    family: Family, values: Mapping[str, float], window=None, k: int | None = None, shift: complex = 0.0
):
    """Eigenpairs of a polynomial family at ``values``: all (dense), in a frequency window, or ``k`` nearest
    ``shift``."""
    if not isinstance(family, PolynomialFamily):
        guesses = getattr(family, "guesses", None)
        if guesses is None:
            raise InvalidInputError("this family has no eigenvalue guesses: pass start=[(lam, u), ...] to campbell")
        return _refined_guesses(family, values, guesses(values, window))
    mats = family.matrices(values)
    n, d = family.n, family.degree
    if (family.sparse and d * n > _DENSE_LIMIT) or k is not None:  # (ARPACK; a small sparse model is solved dense)
        k = k or min(20, d * n - 2)
        # a real operator only for a real family and a real shift (whose conjugate is itself: the eigenvalues
        # near it come in conjugate pairs); otherwise complex, as ARPACK would otherwise take the real part of
        # the shift-inverted operator and return eigenvalues near conj(shift) as well
        # a fixed start vector: ARPACK's default is random, and its result (which of nearly equal eigenvalues,
        # which basis of a multiple one) would differ from run to run
        v0 = np.cos(0.7 * np.arange(1, d * n + 1)) + 1j * np.sin(0.3 * np.arange(1, d * n + 1))
        try:
            lam, Z = _nearest(mats, shift, k, v0)
        except RuntimeError as exc:  # "Factor is exactly singular": the shift is an eigenvalue (rigid-body modes at 0)
            if "singular" not in str(exc):
                raise
            moved = shift + 1e-8 * max(1.0, abs(shift)) * (1 + 1j) * np.sqrt(
                _norm1(mats[0]) / max(_norm1(mats[-1]), 1e-300)
            )
            log.info("the shift %s is an eigenvalue; shifting to %s", shift, moved)
            lam, Z = _nearest(mats, moved, k, v0)
    else:
        A, B = companion_pencil(mats)
        lam, Z = sla.eig(A, B)
    keep = np.isfinite(lam)
    if window is not None:
        keep &= (lam.imag >= window[0]) & (lam.imag <= window[1])
    lam, U = lam[keep], Z[:n, keep]
    order = np.lexsort((lam.real, lam.imag))
    return lam[order], U[:, order]


def _nearest(mats, shift: complex, k: int, v0: np.ndarray):
    """The ``k`` eigenpairs nearest ``shift``: ARPACK on the companion pencil's shift-inverted operator, applied by
    one LU of the ``n x n`` ``L(shift)`` (:func:`~pathfollow.linalg.companion_shift_invert`)."""
    operator = companion_shift_invert(mats, shift)
    theta, Z = spla.eigs(operator, k=k, v0=v0 if operator.dtype == complex else v0.real)
    return shift + 1 / theta, Z


def has_rigid_body_modes(family: PolynomialFamily, values) -> bool:
    """Whether a small polynomial family has eigenvalues at 0 at ``values`` (a singular ``K``)."""
    mats = family.matrices(values)
    K = np.asarray(mats[0].toarray() if sp.issparse(mats[0]) else mats[0])
    s = np.linalg.svd(K, compute_uv=False)
    return bool(s[-1] <= 1e-10 * max(s[0], 1e-300))


def without_rigid_body_modes(family: Family, values, lam: np.ndarray, U: np.ndarray):
    """The start without the eigenvalues at 0 of a singular ``K`` (rigid-body modes: a double zero eigenvalue,
    defective, that no branch can follow; by rounding it splits into ``+-sqrt(eps)`` times the model's
    frequencies), with a log message saying how many were left out."""
    if not isinstance(family, PolynomialFamily):
        return lam, U
    mats = family.matrices(values)
    scale = np.sqrt(_norm1(mats[0]) / max(_norm1(mats[-1]), 1e-300)) or 1.0
    rigid = np.abs(lam) <= 1e-6 * max(scale, float(np.max(np.abs(lam), initial=0.0)))
    if np.any(rigid):
        log.info("%d rigid-body eigenvalue(s) at 0 are not followed", int(rigid.sum()))
    return lam[~rigid], U[:, ~rigid]


def _norm1(A) -> float:
    return float(abs(A).sum(axis=0).max()) if sp.issparse(A) else float(np.abs(A).sum(axis=0).max())


def _refined_guesses(family: Family, values, guesses, tol: float = 1e-10):
    """Eigenpairs of a nonlinear family from approximate eigenvalues (multiple ones repeated).

    Guesses that converge onto an eigenvalue found already are dropped. Each guess is refined by Newton on ``det
    T(lam)`` (``det' = det tr(T^-1 T_lam)``), whose
    basins are wide for analytic characteristic functions; eigenvectors span the null space.
    """
    lams: list[complex] = []
    vectors: list[np.ndarray] = []
    for z in np.unique(np.round(np.asarray(guesses, dtype=complex), 12)):
        lam = complex(z)
        for _ in range(60):
            T = family.matrix(lam, values)
            _, sigma, vh = np.linalg.svd(T)
            if sigma[-1] <= tol * max(1.0, sigma[0]):
                break
            step = 1.0 / np.trace(np.linalg.solve(T, family.dlam(lam, values)))
            lam -= step
            if abs(step) <= 1e-14 * (1 + abs(lam)):
                break
        else:
            raise PathfollowError(f"no eigenvalue found near the guess {z}")
        if any(abs(lam - z0) <= 1e-8 * max(1.0, abs(lam)) for z0 in lams):
            log.info("the guess %s converged onto the eigenvalue %s, found already", z, lam)
            continue  # (its multiplicity is counted from the null space below, once)
        _, sigma, vh = np.linalg.svd(family.matrix(lam, values))
        k = max(1, int(np.sum(sigma <= 1e-8 * max(1.0, sigma[0]))))
        for row in vh[-k:]:
            lams.append(lam)
            vectors.append(row.conj())
    found = np.array(lams)
    U = np.array(vectors).T.reshape(family.n, -1)
    order = np.lexsort((found.real, found.imag))
    return found[order], U[:, order]


def smooth_start(family: Family, param, values, lam: np.ndarray, U: np.ndarray, tol: float):
    """Replace the eigenvector bases of multiple eigenvalues by those that continue smoothly."""
    U = U.copy()
    for cluster in clusters(lam, tol):
        pairs = degenerate_slopes(family, param, values, complex(np.mean(lam[cluster])))
        for idx, (u, _) in zip(cluster, pairs):
            U[:, idx] = u
    return U
