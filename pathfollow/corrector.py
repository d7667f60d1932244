"""Newton correction on bordered systems, tangents and test-function data at converged points."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp

from .errors import InvalidInputError
from .linalg import BorderedFactorization, Factorization, bordered, factor_bordered
from .settings import ContinuationSettings
from .system import System

__all__ = ["StepFailure", "Point", "Corrector"]

_EPS = np.finfo(float).eps


class StepFailure(Exception):
    """A correction or tangent that did not succeed (the caller retries with a smaller step)."""


@dataclass
class Point:
    """A converged point ``X = (x, p)`` with its unit tangent and test-function data.

    ``det_sign``/``det_log`` describe ``B = [[F_x, F_p], [border]]`` (``border = w t_prev``),
    whose determinant has the sign of the branch-point test along a consistently oriented
    branch. ``lu`` keeps the factorisation of ``B`` so that the next step's first Newton
    iteration can reuse it (a chord step); drop it when the point is left behind.
    """

    X: np.ndarray
    t: np.ndarray
    iterations: int
    residual: float
    det_sign: float
    det_log: float
    events: np.ndarray
    s: float = 0.0
    ds: float = 0.0
    lu: Factorization | BorderedFactorization | None = field(default=None, repr=False)
    border: np.ndarray | None = field(default=None, repr=False)
    tau: np.ndarray | None = field(default=None, repr=False)

    @property
    def p(self) -> float:
        return float(self.X[-1])


class Corrector:
    """Newton's method on ``F(X) = 0, row . X = c`` and tangents, with a weighted arclength norm.

    The norm is ``|X|_w^2 = sum(w X^2)`` with ``w = (2 theta / n, ..., 2 theta / n, 2 (1 - theta))``
    unless ``weights`` (one positive number per entry of ``X = (x, p)``) are given.
    """

    def __init__(
        self, system: System, settings: ContinuationSettings, events: Sequence[Callable] = (), weights=None
    ) -> None:
        self.system, self.settings, self.events = system, settings, tuple(events)
        n, theta = system.n, settings.theta
        if weights is None:
            self.weights = np.r_[np.full(n, 2 * theta / n), 2 * (1 - theta)]
        else:
            self.weights = np.asarray(weights, dtype=float)
            if self.weights.shape != (n + 1,) or not np.all(self.weights > 0):
                raise InvalidInputError(f"weights must be {n + 1} positive numbers (one per unknown and the parameter)")
        self.n_factorizations = 0

    def norm(self, v: np.ndarray) -> float:
        return float(np.sqrt(np.sum(self.weights * v * v)))

    def dot(self, a: np.ndarray, b: np.ndarray) -> float:
        return float(np.sum(self.weights * a * b))

    def jacobian(self, X: np.ndarray):
        """``(F_x, F_p)`` at ``X``; a non-finite Jacobian is a step failure."""
        Fx, Fp = self.system.jacobian(X[:-1], X[-1])
        values = Fx.data if sp.issparse(Fx) else Fx
        if not (np.all(np.isfinite(values)) and np.all(np.isfinite(Fp))):
            raise StepFailure(f"the Jacobian is not finite at p = {X[-1]:.12g}")
        return Fx, Fp

    def factor(self, Fx, Fp: np.ndarray, row: np.ndarray, full: bool = False):
        """Factorisation of ``[[F_x, F_p], [row]]`` (counted); ``full`` factors the assembled matrix."""
        self.n_factorizations += 1
        return Factorization(bordered(Fx, Fp, row)) if full else factor_bordered(Fx, Fp, row)

    def newton(
        self, X: np.ndarray, row: np.ndarray, c: float, max_iter: int | None = None, chord: Point | None = None,
        guard: bool = True,
    ):
        """Solve ``F(X) = 0, row . X = c`` from ``X``; returns ``(X, iterations, max|F|)``.

        With ``chord``, the first iteration reuses that point's factorisation (its border
        replaced by ``row`` through a rank-one update): one factorisation fewer per step.
        Aborts (:class:`StepFailure`) when the residual becomes non-finite, when a correction
        makes it grow (the divergence guard), or after ``max_iter`` iterations. ``guard=False``,
        for solves close to a singular point where Newton converges slowly and need not be
        monotone, drops the guard and accepts a small residual without a small last step.
        """
        cfg = self.settings
        max_iter = max_iter or cfg.max_newton
        r = np.r_[self.system.residual(X[:-1], X[-1]), row @ X - c]
        norm_r = np.max(np.abs(r))
        for k in range(1, max_iter + 1):
            if not np.isfinite(norm_r):
                raise StepFailure(f"the residual is not finite near p = {X[-1]:.12g}")
            if k == 1 and chord is not None and chord.lu is not None:
                dX = _bordered_update_solve(chord, row, -r)
            else:
                Fx, Fp = self.jacobian(X)
                dX = self.factor(Fx, Fp, row).solve(-r)
            if not np.all(np.isfinite(dX)):
                raise StepFailure(f"singular corrector matrix near p = {X[-1]:.12g}")
            X = X + dX
            F = self.system.residual(X[:-1], X[-1])
            r = np.r_[F, row @ X - c]
            norm_new = np.max(np.abs(r))
            step, size = np.max(np.abs(dX)), 1 + np.max(np.abs(X))
            small_step = step <= cfg.step_tol * size
            at_roundoff = step <= 1e3 * _EPS * size  # the residual is as small as rounding lets it be
            residual_ok = np.max(np.abs(F)) <= cfg.newton_tol and np.isfinite(norm_new)
            if residual_ok and (small_step or at_roundoff or not guard):
                return X, k, float(np.max(np.abs(F)))
            if guard and norm_new > norm_r and norm_new > cfg.newton_tol and not small_step:
                raise StepFailure(f"Newton diverged (residual grew from {norm_r:.3g} to {norm_new:.3g})")
            norm_r = norm_new
        raise StepFailure(f"Newton did not converge in {max_iter} iterations (residual {norm_r:.3g})")

    def point(self, X: np.ndarray, t_prev: np.ndarray, iterations: int = 0, residual: float | None = None) -> Point:
        """The point at ``X`` with its tangent oriented like ``t_prev``, and its test data."""
        n = self.system.n
        Fx, Fp = self.jacobian(X)
        lu = self.factor(Fx, Fp, self.weights * t_prev)
        tau = lu.solve(np.r_[np.zeros(n), 1.0])
        if lu.singular or not np.all(np.isfinite(tau)):
            raise StepFailure(f"the tangent system is singular at p = {X[-1]:.12g}")
        x, p = X[:-1], float(X[-1])
        if residual is None:
            residual = float(np.max(np.abs(self.system.residual(x, p))))
        events = np.array([float(g(x, p)) for g in self.events])
        border = self.weights * t_prev
        return Point(X, tau / self.norm(tau), iterations, residual, lu.sign, lu.logabsdet, events, lu=lu, border=border, tau=tau)


def _bordered_update_solve(P: Point, row: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``[[F_x, F_p], [row]] y = b`` with the factorisation of ``[[F_x, F_p], [P.border]]`` at P.

    The matrices differ in the last row only (Sherman-Morrison); ``P.tau`` is the old
    matrix's solution for the last unit vector.
    """
    z = P.lu.solve(b)
    u = row - P.border
    return z - P.tau * (u @ z) / (1.0 + u @ P.tau)
