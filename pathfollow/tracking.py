"""Eigenvalue branches tracked to given parameter values: the fast path for large sparse families.

Each branch steps from one requested value to the next. The corrector is a nonlinear
Arnoldi iteration (Voss, BIT 44, 2004): the search space starts from the prediction of the
eigenvector (quadratic extrapolation through the last three points), the polynomial
eigenproblem projected onto it gives the Ritz pair nearest the prediction, and the space
grows by ``L(sigma)^-1 r`` for the Ritz residual ``r``, with a factorisation of ``L`` at a
shift ``sigma`` that is kept over many values and renewed when convergence slows (at every
value when reverse Cuthill-McKee finds a narrow band whose LU costs about a round of the
corrector, after two solves where it costs several). A regular branch
thus costs a few sparse solves per value and an LU now and then; the coefficient matrices
are evaluated once per value for all branches.

Identity is kept by eigenvector angles, as in the arclength method, but measured from the
prediction: a step is halved when its corrected eigenvector lies more than ``max_angle``
from the predicted one (a jump to a neighbour lands far from the prediction; the corrector
stops as soon as its Ritz vector is that far), and before any solve when the secant and
quadratic predictions differ by more than that. Against fine dense sweeps of the FD string
(N = 40 and 100) every branch keeps its track up to ``max_angle`` = 0.3; the default is 0.2.
An interval where stepping in the parameter is not safe is handed to
:func:`~pathfollow.eigenbranch.follow_eigenvalue` (pseudo-arclength), which passes
exceptional points by its documented convention and records them: where the eigenvalue
reaches or leaves the real axis of a real family, the imaginary axis of a gyroscopic one, or
either axis of a family with complex coefficients (PT-symmetric ones among them): only an EP on
the path can do that; where two branches land on one eigenpair; and where halving reaches its floor. Branches from a
multiple starting eigenvalue leave it along the
eigenvectors and slopes of its degenerate perturbation problem (the first interval goes to
arclength continuation only where that problem does not separate them).
"""

from __future__ import annotations

import cmath
import logging
import threading
import warnings
from collections.abc import Mapping, Sequence
from contextlib import contextmanager
from functools import cached_property
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.linalg.lapack as lapack
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from scipy.optimize import linear_sum_assignment
from threadpoolctl import ThreadpoolController
from tqdm.auto import tqdm

from .band import Band
from .branchep import BranchEP
from .eigenbranch import (
    EigenBranch,
    clusters,
    degenerate_slopes,
    eigen_branch,
    follow_eigenvalue,
    rounding_scale,
    set_krein_signs,
)
from .errors import InvalidInputError, PathfollowError
from .families import Family, PolynomialFamily, horner
from .linalg import companion_matrix, companion_pencil

__all__ = ["track_branches", "EigenpairCorrector", "one_blas_thread"]

log = logging.getLogger(__name__)


class _Pattern:
    """The sparsity pattern of a sparse family's coefficients (canonical CSR) and where their entries go: in the
    stack of the coefficients (for block products), in their rows (for norms) and in the band of the LU. Values
    on one pattern share it: theirs are gathers of their concatenated data. Not changed once made."""

    def __init__(self, mats: list[sp.csr_matrix], band: Band | None) -> None:
        self.count, self.index = len(mats), [(A.indptr, A.indices) for A in mats]
        offsets = np.cumsum([0] + [A.nnz for A in mats])
        self.indptr = np.concatenate([[0]] + [A.indptr[1:] + k for A, k in zip(mats, offsets)])
        self.indices = np.concatenate([A.indices for A in mats])
        self.rows = np.repeat(np.arange(len(self.indptr) - 1), np.diff(self.indptr))
        self.shape = (len(mats) * mats[0].shape[0], mats[0].shape[1])
        layout = band.layout(mats) if band is not None else None
        self.slots = None if layout is None else layout[0]
        self.where = (
            None if layout is None else np.concatenate([k * len(layout[0]) + w for k, w in enumerate(layout[1])])
        )

    def holds(self, mats) -> bool:
        """Whether the CSR ``mats`` are on this pattern (the same index arrays)."""
        return len(mats) == self.count and all(
            np.array_equal(A.indptr, p) and np.array_equal(A.indices, q) for A, (p, q) in zip(mats, self.index)
        )

    def stack(self, data: np.ndarray) -> sp.csr_matrix:
        """``vstack`` of the coefficients, complex (for products with complex vectors without casting each time)."""
        return sp.csr_matrix((data.astype(complex), self.indices, self.indptr), shape=self.shape)

    def norms(self, data: np.ndarray) -> np.ndarray:
        """``||A_j||_inf`` of every coefficient."""
        sums = np.bincount(self.rows, weights=np.abs(data), minlength=self.shape[0])
        return sums.reshape(self.count, -1).max(axis=1, initial=0.0)

    def entries(self, data: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
        """The coefficients on their band slots (:meth:`Band.entries`), or None without a band or outside it."""
        if self.slots is None:
            return None
        compact = np.zeros((self.count, len(self.slots)), dtype=complex)
        compact.reshape(-1)[self.where] = data
        return self.slots, compact


class _Layout:
    """A sparse family's coefficient pattern kept from one parameter value to the next (:class:`_Pattern`): a value
    on the pattern seen last (the usual case) gathers its stack, norms and band entries in a few array operations,
    where building them afresh costs some 0.3 ms at 2,000 DOF, as much as a round of the corrector."""

    def __init__(self, band: Band | None) -> None:
        self.band = band
        self.last: _Pattern | None = None

    def gather(self, mats) -> tuple[list, _Pattern, np.ndarray]:
        """The coefficients as canonical CSR matrices, their pattern, and their entries concatenated in its order."""
        mats = [A if getattr(A, "format", None) == "csr" else sp.csr_matrix(A) for A in mats]
        pattern = self.last
        if pattern is None or not pattern.holds(mats):
            mats = [A.copy() for A in mats]  # (the caller's matrices are left as they are)
            for A in mats:
                A.sum_duplicates()
            pattern = self.last = _Pattern(mats, self.band)
        return mats, pattern, np.concatenate([A.data for A in mats])


class _At:
    """A polynomial family at one parameter value: its coefficients stacked for block products, their infinity
    norms (``norms``) and, for a sparse family, their entries on their pattern (from ``layout``, shared between
    values)."""

    def __init__(self, family: PolynomialFamily, values: Mapping[str, float], layout: _Layout | None) -> None:
        self.mats = family.matrices(values)
        self.n, self.d = family.n, family.degree
        self.band = layout.band if layout is not None else None
        self._pattern: _Pattern | None = None
        if layout is not None:
            self.mats, self._pattern, self._data = layout.gather(self.mats)
            self.stack = self._pattern.stack(self._data)
        else:
            self.stack = np.vstack([A.toarray() if sp.issparse(A) else A for A in self.mats]).astype(complex)

    @cached_property
    def norms(self) -> np.ndarray:
        """``||A_j||_inf`` of every coefficient (for the corrector's tolerance; the tracker's is fixed)."""
        if self._pattern is not None:
            return self._pattern.norms(self._data)
        return np.abs(self.stack).sum(axis=1).reshape(self.d + 1, self.n).max(axis=1)

    @cached_property
    def entries(self) -> tuple[np.ndarray, np.ndarray] | None:
        """The coefficients' entries in the band, gathered on the first factorisation (a prediction good
        enough needs none); None without a band or where they reach outside it: a general sparse LU then."""
        return self._pattern.entries(self._data) if self._pattern is not None else None

    def shift(self, sigma: complex):
        """A solver of ``L(sigma) x = b``; a shift exactly on an eigenvalue (an exact prediction) is moved
        off it by a relative 1e-8."""
        for offset in (0.0, 1e-8 * max(1.0, abs(sigma)) * (1 + 1j)):
            try:
                return self._factor(sigma + offset)
            except PathfollowError:
                if offset:
                    raise
        raise AssertionError("unreachable")

    def _factor(self, sigma: complex):
        entries = self.entries
        if self.band is not None and entries is not None:
            lu = self.band.factor(entries, sigma ** np.arange(self.d + 1), self.n)
            if lu.singular:
                raise PathfollowError(f"L(sigma) is singular at sigma = {sigma} (a zero pivot of the band LU)")
            return lu.solve
        L = horner(self.mats, sigma)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("error", sla.LinAlgWarning)
                if sp.issparse(L):
                    return spla.splu(L.tocsc()).solve
                lu = sla.lu_factor(L, check_finite=True)
        except (RuntimeError, ValueError, sla.LinAlgWarning) as exc:
            raise PathfollowError(f"L(sigma) is singular at sigma = {sigma}: {exc}") from exc
        return lambda b: sla.lu_solve(lu, b)


def _projected_eig(G: np.ndarray):
    """Finite eigenpairs of the small polynomial ``sum_j lam^j G[j]`` (companion form)."""
    d, k = G.shape[0] - 1, G.shape[1]
    if k == 1 and d == 2:  # a scalar quadratic, in closed form unless its leading coefficient vanishes
        c, b, a = (complex(g) for g in G[:, 0, 0])
        if abs(a) * 1e8 * max(1.0, abs(a), abs(b), abs(c)) > abs(b) + abs(c):
            root = cmath.sqrt(b * b - 4 * a * c)
            q = -0.5 * (b + root if (b.conjugate() * root).real >= 0 else b - root)  # no cancellation
            return np.array([q / a, c / q if q != 0 else 0j]), np.ones((1, 2), dtype=complex)
    big = 1e8 * max(1.0, float(np.abs(G).max()))
    # LAPACK directly: numpy's checks cost more than these tiny problems
    _, _, X, info = lapack.zgesv(G[d], np.concatenate(G[:d], axis=1))
    if info == 0:
        theta, _, Z, info = lapack.zgeev(companion_matrix(-X), compute_vl=0)
        if info == 0 and np.isfinite(theta).all() and np.abs(theta).max() < big:
            return theta, Z[:k]
    # a (nearly) singular projected leading coefficient: the generalised problem, finite eigenvalues
    theta, Z = sla.eig(*companion_pencil(G), check_finite=False)
    keep = np.isfinite(theta)
    return theta[keep], Z[:k, keep]


class _Workspace:
    """The arrays of a search space, allocated once and reused by every step of a tracker: a space allocated
    per step pages in some 5 MB of fresh memory at each step of a 20,000-DOF rotor. Not shared between threads."""

    def __init__(self) -> None:
        self._arrays: tuple[np.ndarray, ...] | None = None

    def arrays(self, capacity: int, d1: int, n: int) -> tuple[np.ndarray, ...]:
        """``(V, Vc, AV, G)``: the rows of the basis, their conjugates, ``A_j V`` and the projections."""
        if self._arrays is None or self._arrays[2].shape != (capacity, d1, n):
            self._arrays = (
                np.empty((capacity, n), dtype=complex),
                np.empty((capacity, n), dtype=complex),
                np.empty((capacity, d1, n), dtype=complex),
                np.empty((d1, capacity, capacity), dtype=complex),
            )
        return self._arrays


class _Space:
    """An orthonormal search space ``V`` (rows) with ``A_j V`` and the projections ``V^H A_j V``.

    ``AV[k, j]`` is ``A_j V[k]``, stored by row so that combinations are single matrix products.
    """

    def __init__(self, at: _At, capacity: int, workspace: _Workspace | None = None) -> None:
        self.at, self.m = at, 0
        self.V, self.Vc, self.AV, self.G = (workspace or _Workspace()).arrays(capacity, at.d + 1, at.n)

    def add(self, t: np.ndarray) -> bool:
        """Append ``t`` orthogonalised against the space; False if the space holds it already (or is full)."""
        m, V, Vc, n, d1 = self.m, self.V, self.Vc, self.at.n, self.at.d + 1
        size = norm = np.sqrt(np.vdot(t, t).real)
        for _ in range(2 if m else 0):  # classical Gram-Schmidt, repeated once if it cancelled (Kahan)
            t = t - (Vc[:m] @ t) @ V[:m]
            previous, norm = norm, np.sqrt(np.vdot(t, t).real)
            if norm > 0.7 * previous:
                break
        if not norm > 1e-10 * size or m == len(V):
            return False
        np.multiply(t, 1 / norm, out=V[m])
        np.conjugate(V[m], out=Vc[m])
        self.AV[m] = np.asarray(self.at.stack @ V[m]).reshape(d1, n)
        self.G[:, : m + 1, m] = self.AV[m] @ Vc[: m + 1].T
        if m:
            self.G[:, m, :m] = (self.AV[:m].reshape(m * d1, n) @ Vc[m]).reshape(m, d1).T
        self.m += 1
        return True

    def residual(self, lam: complex, y: np.ndarray) -> np.ndarray:
        """``L(lam) V^T y``."""
        m = len(y)
        weights = np.multiply.outer(y, lam ** np.arange(self.at.d + 1))
        return weights.ravel() @ self.AV[:m].reshape(m * (self.at.d + 1), self.at.n)


def _refine(
    at: _At,
    lam_pred: complex,
    u_pred: np.ndarray,
    solve,
    tol: float,
    mac_min: float,
    max_rounds: int = 10,
    workspace: _Workspace | None = None,
):
    """Nonlinear Arnoldi from the unit ``u_pred``: the eigenpair nearest the prediction ``(lam_pred, u_pred)``.

    Each round projects the polynomial eigenproblem onto the space, takes the Ritz pair
    nearest the prediction (distance to the predicted eigenvalue plus ``1 - MAC`` with the
    predicted eigenvector) and grows the space by ``solve(r)`` for its residual ``r``.
    Returns ``(lam, u, solves)`` with ``|L(lam) u| <= tol`` and ``|u| = 1``, or None. Once the
    space holds a solve, the Ritz vector's MAC barely changes (by 4e-4 at most along the FD
    string); a Ritz pair whose MAC is below ``mac_min`` then is returned as it is, unconverged,
    for the caller to reject.
    """
    space = _Space(at, 1 + max_rounds, workspace)
    space.add(u_pred)  # the first basis vector: MAC with the prediction is |y_0|^2 / |y|^2
    scale = max(1.0, abs(lam_pred))
    for rounds in range(max_rounds + 1):
        m = space.m
        try:
            theta, Y = _projected_eig(space.G[:, :m, :m])
        except np.linalg.LinAlgError:
            return None
        squares = Y.real**2 + Y.imag**2
        size = squares.sum(axis=0)
        mac = squares[0] / size
        i = int(np.argmin(np.abs(theta - lam_pred) / scale + 1 - mac))
        lam, y = complex(theta[i]), Y[:, i] / np.sqrt(size[i])  # V is orthonormal: |V y| = |y|
        if rounds and mac[i] < mac_min:
            return lam, y @ space.V[:m], rounds
        r = space.residual(lam, y)
        norm = np.sqrt(np.vdot(r, r).real)
        if norm <= tol:
            return lam, y @ space.V[:m], rounds
        if rounds == max_rounds or not np.isfinite(norm) or not space.add(solve(r)):
            return None
    return None


def _shift(lam_pred: complex, lam_last: complex) -> complex:
    """The shift of a new factorisation: the predicted eigenvalue, or near the last one when no prediction."""
    if abs(lam_pred - lam_last) > 1e-8 * max(1.0, abs(lam_last)):
        return lam_pred
    return lam_last + 1e-6 * max(1.0, abs(lam_last)) * (1 + 1j)


def _axes(family: PolynomialFamily, values: Mapping[str, float]) -> tuple[bool, bool]:
    """Which of (the real, the imaginary) axis eigenvalues can reach or leave only at an EP: the real one of a
    real family (its spectrum is closed under conjugation), the imaginary one too if it is gyroscopic (closed
    under ``lam -> -conj(lam)``); both for a family with complex coefficients, which may be PT-symmetric (its
    symmetry is not checked: a plain crossing of an axis handed over costs little where it is rare)."""
    real = not any(np.any((A.data if sp.issparse(A) else np.asarray(A)).imag) for A in family.matrices(values))
    gyroscopic = getattr(family, "is_gyroscopic", lambda values: False)(values)
    return True, (gyroscopic or not real)


def _on_axes(lam: complex) -> tuple[bool, bool]:
    tiny = 1e-8 * max(1.0, abs(lam))
    return abs(lam.imag) <= tiny, abs(lam.real) <= tiny


def _combination(weights: np.ndarray, vectors) -> np.ndarray:
    """``sum_i weights[i] vectors[i]``, without stacking the vectors into a new array first."""
    out = weights[0] * vectors[0]
    for c, v in zip(weights[1:], vectors[1:]):
        out += c * v
    return out


class _Branch:
    """The state of one tracked branch."""

    def __init__(self, lam: complex, u: np.ndarray, p: float) -> None:
        u = u / np.linalg.norm(u)
        self.p, self.lam, self.u = [p], [complex(lam)], [u]
        self.history = [(p, complex(lam), u)]  # the last accepted points, substeps included
        self.slope = None  # d lam / dp at a multiple starting eigenvalue, for the first prediction
        self.solve = None  # L(sigma)^-1
        self.handover = False  # the next interval goes to arclength continuation
        self.by_arclength = False  # the last interval went there
        self.level = 0  # the last accepted substep was 2^-level of an interval
        self.eps: list[BranchEP] = []
        self.status, self.message = "completed", ""

    def predict(self, p: float) -> tuple[complex, np.ndarray, float]:
        """Prediction of the eigenpair at ``p`` (unit eigenvector) by Lagrange extrapolation through the last
        three points, and its estimated angle error: how far the secant prediction through two lies from it."""
        ps, lams, us = zip(*self.history)
        if len(ps) == 1:
            return lams[0] + (self.slope or 0.0) * (p - ps[0]), us[0], 0.0
        a, b = ps[-2:]
        secant = np.zeros(len(ps))
        secant[-2:] = (p - b) / (a - b), (p - a) / (b - a)
        if len(ps) == 2:
            u = _combination(secant, us)
            return complex(secant @ lams), u / np.linalg.norm(u), 0.0
        w = np.array(
            [
                (p - ps[j]) * (p - ps[k]) / ((ps[i] - ps[j]) * (ps[i] - ps[k]))
                for i, j, k in ((0, 1, 2), (1, 2, 0), (2, 0, 1))
            ]
        )
        u = _combination(w, us)
        error = u - _combination(secant, us)
        size = np.linalg.norm(u)
        return complex(w @ lams), u / size, float(np.linalg.norm(error)) / size

    def accept(self, p: float, lam: complex, u: np.ndarray, output: bool) -> None:
        phase = np.vdot(self.history[-1][2], u)  # phases aligned along the history, for extrapolation
        u = u * (abs(phase) / phase) if phase != 0 else u
        self.history = [*self.history[-2:], (p, lam, u)]
        self.slope = None
        if output:
            self.p.append(p)
            self.lam.append(lam)
            self.u.append(u)


# one BLAS thread: the products here are small, and more threads only spin (and fight any other process)
_CONTROLLER: list = []
_BLAS: dict[str, Any] = {"inside": 0, "limiter": None}  # how many contexts are open (in any thread), and their limit
_BLAS_LOCK = threading.Lock()


@contextmanager
def one_blas_thread():
    """A context (or decorator) of one BLAS thread, for many small products and solves. The limit is the process's:
    set when the first context opens (in any thread), restored when the last one closes, so a nested one costs
    nothing and a loop of corrections sets it once (a controller made once: ``threadpool_limits`` inspects the
    loaded libraries at every call, which would cost more than a small evaluation)."""
    with _BLAS_LOCK:
        if not _BLAS["inside"]:
            if not _CONTROLLER:
                _CONTROLLER.append(ThreadpoolController())
            _BLAS["limiter"] = _CONTROLLER[0].limit(limits=1, user_api="blas")
        _BLAS["inside"] += 1
    try:
        yield
    finally:
        with _BLAS_LOCK:
            _BLAS["inside"] -= 1
            if not _BLAS["inside"]:
                _BLAS["limiter"].restore_original_limits()
                _BLAS["limiter"] = None


@one_blas_thread()
def track_branches(
    family: Family,
    param: str,
    values: Mapping[str, float],
    p0: float,
    p_eval: Sequence[float],
    starts: Sequence[tuple[complex, np.ndarray]],
    *,
    max_angle: float = 0.2,
    max_halvings: int = 12,
    renew_after: int | None = None,
    progress: bool | None = None,
    labels: Sequence[str] | None = None,
    **changes: Any,
) -> list[EigenBranch]:
    """Branches from the eigenpairs ``starts`` at ``p0``, each at exactly ``p_eval`` (all on one side of ``p0``).

    ``changes`` are continuation settings for the intervals handed to arclength continuation.
    A branch whose handed-over interval fails keeps its points, with status and message.
    """
    if not isinstance(family, PolynomialFamily):
        raise InvalidInputError('tracking needs a polynomial family; use method="arclength" for this one')
    wanted = np.asarray(p_eval, dtype=float)
    side = np.sign(wanted - p0)
    if np.any(side * side[np.argmax(np.abs(side))] < 0):
        raise InvalidInputError(f"p_eval must lie on one side of the start {param} = {p0:g}")
    grid = np.unique(np.r_[p0, wanted])
    tracker = _Tracker(
        family,
        param,
        values,
        grid if grid[0] == p0 else grid[::-1],
        starts,
        max_angle,
        max_halvings,
        renew_after,
        labels,
        changes,
    )
    tracker.run(progress)
    return tracker.results(wanted)


class _Tracker:
    """The branches of :func:`track_branches`, stepped together from value to value of ``grid``."""

    def __init__(
        self,
        family,
        param: str,
        values: Mapping[str, float],
        grid: np.ndarray,
        starts: Sequence[tuple[complex, np.ndarray]],
        max_angle: float,
        max_halvings: int,
        renew_after: int | None,
        labels: Sequence[str] | None,
        changes: Mapping[str, Any],
    ) -> None:
        self.family, self.param, self.grid = family, param, grid
        self.values = {k: v for k, v in values.items() if k != param}
        self.max_angle, self.max_halvings, self.labels, self.changes = max_angle, max_halvings, labels, dict(changes)
        self.band = self._band() if family.sparse else None
        self.layout = _Layout(self.band) if family.sparse else None
        self.renew_after = renew_after if renew_after is not None else self._renew_after()
        self.at_cache: dict[float, _At] = {}
        lam0 = np.array([complex(lam) for lam, _ in starts])
        self.branches = [_Branch(lam, u, grid[0]) for lam, u in starts]
        start = {**self.values, param: grid[0]}
        for cluster in clusters(lam0, 1e-7):
            _leave_multiple(family, param, start, [self.branches[i] for i in cluster])
        # the tolerance of the arclength method: a unit residual down to rounding in ||L||
        lam_max = complex(lam0[np.argmax(np.abs(lam0))]) if len(lam0) else 0.0
        self.tol = max(1e-10, 1e3 * np.finfo(float).eps * rounding_scale(family, lam_max, start))
        self.cos_max, self.sin_max = np.cos(max_angle), np.sin(max_angle)
        self.mac_min = self.cos_max**2 - 1e-3  # a corrector turning beyond this stops early; its result is rejected
        self.symmetric = _axes(family, start)
        self.workspace = _Workspace()

    def _renew_after(self) -> int:
        """How many solves a shift may need before the next value gets a new one (``renew_after``).

        A general sparse LU costs many solves: 3. A band LU of ``n kl (kl + ku)`` below 4e5 multiply-adds costs
        about what a round of the corrector does (its solve, products and projected problem), and a fresh shift at
        every value converges in a round: 0. Above (a beam of 5,000 DOF and more) it costs several rounds: 2. At
        2,000 DOF 0 is 10% faster than 2; at 20,000, 2 is 25% faster (129 band LUs over 100 speeds where 899), the
        eigenvalues to 1e-8 where 1e-10 (residuals within the same tolerance)."""
        if self.band is None:
            return 3
        return 2 if self.family.n * self.band.kl * (self.band.kl + self.band.ku) >= 4e5 else 0

    def _band(self) -> Band | None:
        """The band LU's layout, from the pattern at both ends and in between (where the model is defined)."""
        grid, at = self.grid, lambda p: self.family.matrices({**self.values, self.param: float(p)})
        samples = [at(grid[0])]
        for p in (np.mean(grid[[0, -1]]), grid[-1]):
            try:
                samples.append(at(p))
            except PathfollowError:
                pass
        band = Band(samples)
        return band if band.narrow else None

    def at(self, p: float) -> _At:
        if p not in self.at_cache:
            if len(self.at_cache) > 64:
                self.at_cache.pop(next(iter(self.at_cache)))
            self.at_cache[p] = _At(self.family, {**self.values, self.param: p}, self.layout)
        return self.at_cache[p]

    def label(self, i: int) -> str:
        return self.labels[i] if self.labels is not None else f"branch {i}"

    def run(self, progress: bool | None) -> None:
        grid, branches = self.grid, self.branches
        for k in tqdm(
            range(1, len(grid)), desc="tracking", disable=None if progress is None else not progress, leave=False
        ):
            p_to = grid[k]
            lo, hi = sorted((grid[k - 1], p_to))
            for p in [p for p in self.at_cache if not lo <= p <= hi]:  # (a value's coefficients: ~16 MB at 20k DOF)
                del self.at_cache[p]
            active = [i for i, br in enumerate(branches) if br.status == "completed" and br.p[-1] != p_to]
            for i in active:
                br = branches[i]
                if br.handover or not self.step(br, p_to):
                    br.handover = False
                    self.hand_over(i, br, k)
                else:
                    br.by_arclength = False
            # two branches on one eigenpair: one of them jumped; redo by arclength those that stepped here
            done = [i for i in active if branches[i].status == "completed"]
            for pair in _duplicates([branches[i] for i in done], self.cos_max):
                for m in (done[pair[0]], done[pair[1]]):
                    br = branches[m]
                    if not br.by_arclength:
                        for seq in (br.p, br.lam, br.u):
                            seq.pop()
                        self.hand_over(m, br, k)

    def step(self, br: _Branch, p_to: float) -> bool:
        """Advance ``br`` from its last output value to ``p_to``; False to hand the interval over.

        Substeps are dyadic fractions of the interval (values shared by the branches, whose
        matrices are cached); a rejected step is halved, an accepted one doubled, starting
        from twice the substep that last worked.
        """
        p_from, done = br.p[-1], 0
        level = max(br.level - 1, 0)
        while done < 2**level:
            q = p_to if done + 1 == 2**level else p_from + (p_to - p_from) * (done + 1) / 2**level
            lam_pred, u_pred, spread = br.predict(q)
            lam_last = br.history[-1][1]
            if level < self.max_halvings and spread > self.sin_max:  # too uncertain a prediction: shorter, unsolved
                level, done = level + 1, 2 * done
                continue
            got = self._correct(br, q, lam_pred, u_pred, lam_last)
            if got is None or abs(np.vdot(u_pred, got[1])) < self.cos_max:
                if level == self.max_halvings:
                    return False
                level, done = level + 1, 2 * done
                continue
            lam, u, solves = got
            if any(np.logical_and(self.symmetric, np.not_equal(_on_axes(lam), _on_axes(lam_last)))):
                return (
                    False  # an EP on the path (a symmetry axis reached or left): arclength passes it by its convention
                )
            if solves > self.renew_after:  # slow convergence: a shift nearer the branch for the next values
                br.solve = None
            br.accept(q, lam, u, output=q == p_to)
            done += 1
            br.level = level
            if level and done % 2 == 0:
                level, done = level - 1, done // 2
        return True

    def _correct(self, br: _Branch, q: float, lam_pred: complex, u_pred: np.ndarray, lam_last: complex):
        """The corrector at ``q`` with the branch's shift, renewed and retried once where it fails."""
        got = None
        for renew in (br.solve is None, True):
            try:
                if renew:
                    br.solve = self.at(q).shift(_shift(lam_pred, lam_last))
                got = _refine(self.at(q), lam_pred, u_pred, br.solve, self.tol, self.mac_min, workspace=self.workspace)
            except PathfollowError:
                got = None
            if got is not None or renew:
                break
        return got

    def hand_over(self, i: int, br: _Branch, k: int) -> None:
        """The interval to ``grid[k]`` by arclength continuation; to the next value as well when an EP
        ends it (a branch is never left on an EP, where stepping cannot start)."""
        grid = self.grid
        p_from, targets = br.p[-1], [grid[k]]
        while True:
            arc = follow_eigenvalue(
                self.family,
                self.param,
                (p_from, targets[-1]),
                br.lam[-1],
                br.u[-1],
                self.values,
                p_eval=[p_from, *targets],
                max_angle=self.max_angle,
                label=self.label(i),
                **self.changes,
            )
            tiny = 1e-12 * max(1.0, abs(targets[-1]))
            if (
                arc.status != "completed"
                or k + len(targets) >= len(grid)
                or not any(abs(ep.p - targets[-1]) <= tiny for ep in arc.exceptional_points)
            ):
                break
            targets.append(grid[k + len(targets)])
        if arc.status != "completed":
            br.status, br.message = arc.status, arc.message
            return
        br.eps.extend(arc.exceptional_points)
        br.by_arclength = True
        br.history, br.solve = [(p_from, br.lam[-1], br.u[-1])], None
        for q, lam, u in zip(targets, arc.eigenvalue[1:], arc.eigenvector[1:]):
            br.accept(q, complex(lam), u / np.linalg.norm(u), output=True)
        br.history = br.history[-1:]  # no secant across an EP

    def results(self, wanted: np.ndarray) -> list[EigenBranch]:
        """Each branch at the values asked for, in their order (repeats included), with its Krein signs."""
        out = []
        for i, br in enumerate(self.branches):
            if br.status != "completed":
                log.warning("%s: %s", self.label(i), br.message)
            keep = np.flatnonzero(np.isin(br.p, wanted))
            br.p, br.lam, br.u = [br.p[k] for k in keep], [br.lam[k] for k in keep], [br.u[k] for k in keep]
            if br.status == "completed":
                at_p = {p: k for k, p in enumerate(br.p)}
                order = [at_p[p] for p in wanted]
                br.p, br.lam, br.u = [br.p[k] for k in order], [br.lam[k] for k in order], [br.u[k] for k in order]
            vectors = np.array(br.u, dtype=complex).reshape(len(br.p), self.family.n)
            out.append(eigen_branch(br.p, br.lam, vectors, None, br.eps, br.status, br.message, self.label(i)))
            br.u = []  # (copied into the EigenBranch's array: the output is not held twice)
        set_krein_signs(self.family, self.param, self.values, out)
        return out


def _leave_multiple(family: Family, param: str, values: Mapping[str, float], cluster: list[_Branch]) -> None:
    """Branches starting on one multiple eigenvalue: each gets one of the eigenvectors that continue
    smoothly and its first-order slope (the degenerate perturbation problem), assigned by MAC; where
    that problem does not resolve them, their first interval goes to arclength continuation."""
    try:
        pairs = degenerate_slopes(family, param, values, complex(np.mean([br.lam[0] for br in cluster])))
    except (PathfollowError, np.linalg.LinAlgError):
        pairs = []
    if len(pairs) != len(cluster):
        for br in cluster:
            br.handover = True
        return
    smooth = np.array([u / np.linalg.norm(u) for u, _ in pairs]).T
    mac = np.abs(np.array([br.u[0] for br in cluster]).conj() @ smooth) ** 2
    for i, j in zip(*linear_sum_assignment(-mac)):
        br = cluster[i]
        br.u[0] = smooth[:, j]
        br.history, br.slope = [(br.p[0], br.lam[0], smooth[:, j])], pairs[j][1]


def _duplicates(branches: list[_Branch], cos_max: float) -> list[tuple[int, int]]:
    """Pairs of branches whose last points are one eigenpair (same eigenvalue, parallel eigenvectors)."""
    if len(branches) < 2:
        return []
    lam = np.array([br.lam[-1] for br in branches])
    tiny = 1e-8 * max(1.0, float(np.max(np.abs(lam))))
    out = []
    for i, j in zip(*np.nonzero(np.triu(np.abs(lam[:, None] - lam[None, :]) <= tiny, 1))):
        if abs(np.vdot(branches[i].u[-1], branches[j].u[-1])) >= cos_max:
            out.append((int(i), int(j)))
    return out


class EigenpairCorrector:
    """The eigenpair of a polynomial family nearest a prediction, at any value of one parameter.

    The tracker's corrector made callable on its own, for evaluating branches between their
    points (:meth:`pathfollow.CampbellDiagram.eigenpair` and the crossing search): the
    nonlinear Arnoldi iteration :func:`_refine` from the predicted eigenvector, with
    ``L(sigma)`` factorised at the predicted eigenvalue (a band LU where reverse Cuthill-McKee
    finds a narrow band, as in :func:`track_branches`). From a good prediction that is one
    cheap factorisation of the ``n x n`` complex ``L`` and a few solves, where Newton on the
    real-ified eigenpair system factorises a ``(2n + 2)``-sized sparse matrix at every
    iteration. The residual target is the tracker's (``1e3 eps`` times the size of the terms of
    ``L(lam) u``, at least 1e-10): the eigenvalue is then as accurate as the arclength method's.

    The coefficients at the last ``cache`` parameter values are kept: two branches evaluated
    at one value (a crossing search) evaluate them once. Threads may share a corrector (each
    gets its own workspace).

    Parameters
    ----------
    family : PolynomialFamily
    param : str
        The parameter that varies from call to call.
    values : mapping
        The other parameters' values (``param``'s own, if given, is ignored).
    samples : sequence of float
        Values of ``param`` at which to read the coefficients' sparsity pattern (the span's
        ends and middle, say) for the band; a pattern reaching outside that band at another
        value is factorised by a general sparse LU there.
    max_angle : float
        A corrected eigenvector more than this angle (radians) from the predicted one is a
        jump to another branch: the call returns None.
    """

    def __init__(
        self,
        family,
        param: str,
        values: Mapping[str, float],
        samples: Sequence[float] = (),
        max_angle: float = 0.2,
        cache: int = 8,
    ) -> None:
        if not isinstance(family, PolynomialFamily):
            raise InvalidInputError("EigenpairCorrector needs a polynomial family")
        self.family, self.param, self.cache = family, param, int(cache)
        self.values = {k: v for k, v in values.items() if k != param}
        band = None
        if family.sparse:
            patterns = []
            for p in samples:
                try:
                    patterns.append(family.matrices({**self.values, param: float(p)}))
                except PathfollowError:
                    pass
            if patterns:
                band = Band(patterns)
                band = band if band.narrow else None
        self.layout = _Layout(band) if family.sparse else None
        self.cos_max = float(np.cos(max_angle))
        self.mac_min = self.cos_max**2 - 1e-3
        self._at: dict[float, _At] = {}
        self._workspaces: dict[int, _Workspace] = {}  # one per thread calling

    def at(self, p: float) -> _At:
        """The coefficients at ``p`` (cached)."""
        p = float(p)
        if p not in self._at:
            if len(self._at) >= self.cache:
                self._at.pop(next(iter(self._at)))
            self._at[p] = _At(self.family, {**self.values, self.param: p}, self.layout)
        return self._at[p]

    def __call__(self, p: float, lam_pred: complex, u_pred: np.ndarray) -> tuple[complex, np.ndarray] | None:
        """``(lam, u)`` at ``p`` with ``|L(lam) u| <= tol``, ``|u| = 1``, the eigenvector within ``max_angle`` of
        ``u_pred`` and in its phase (``u_pred^H u > 0``); None when the corrector fails or lands farther
        (then use a more careful method). One BLAS thread, as in :func:`track_branches`."""
        at = self.at(p)
        lam_pred = complex(lam_pred)
        u_pred = np.asarray(u_pred, dtype=complex)
        u_pred = u_pred / np.linalg.norm(u_pred)
        scale = float(at.norms @ (abs(lam_pred) ** np.arange(len(at.norms))))  # rounding_scale, from cached norms
        tol = max(1e-10, 1e3 * np.finfo(float).eps * scale)
        factored: list = []

        def solve(b: np.ndarray) -> np.ndarray:  # factorised on first use: a prediction this good needs no solve
            if not factored:
                factored.append(at.shift(lam_pred))
            return factored[0](b)

        try:
            with one_blas_thread():
                workspace = self._workspaces.setdefault(threading.get_ident(), _Workspace())
                got = _refine(at, lam_pred, u_pred, solve, tol, self.mac_min, workspace=workspace)
        except PathfollowError:
            return None
        if got is None:
            return None
        lam, u, _ = got
        phase = np.vdot(u_pred, u)
        if abs(phase) < self.cos_max:
            return None
        return lam, u * (abs(phase) / phase)  # the prediction's phase
