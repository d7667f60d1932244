"""Newton correction on bordered systems, tangents and test-function data at converged points.

Convergence relative to the rounding floor
------------------------------------------
``newton_tol`` is an absolute target for ``max|F|``, but a residual computed in floating
point cannot drop below the rounding error of the terms that make it up: for the Bratu
problem on ``n`` nodes ``F = A u + p exp(u)`` with ``|A| ~ 4 (n + 1)^2``, so on 2000 nodes
``max|F|`` stagnates near ``eps * 4e6 * |u|``, about 1e-9, whatever Newton does. An
absolute ``1e-10`` is then unreachable and every step fails; in scaled units (``F`` in
micro-units) the same problem would need a tolerance a million times larger. So the test
is ``max|F| <= max(newton_tol, floor)`` with the floor of :meth:`Corrector.rounding_floor`,

    floor = 100 * eps * (||F_x||_inf * ||x||_inf + ||F_p||_inf * |p|),

the first-order size of the terms of ``F`` at the point (``||F_x||_inf ||x||_inf`` bounds
``sum_j |dF_i/dx_j| |x_j|``, the magnitude of a linear residual's terms; a constant term
shows up through the point it is balanced by). The floor is invariant under a change of
units of ``x`` and scales with ``F``, so a problem in other units converges alike; where it
lies below ``newton_tol`` (every problem of order one) ``newton_tol`` stays the target. The
factor 100 leaves a margin over the rounding actually seen (0.5 - 0.8 times the bracket on
Bratu's problem for n = 200 and 2000), and the step test (``step_tol``) still has to hold,
so the loosened residual test never accepts an unconverged point, unless the residual, below
the floor, stopped falling (it did not halve): that step was driven by rounding, and so would
the next be. (A finite-element rotor of 10^5 DOF in SI units, whose element stiffness grows as
the cube of the mesh's refinement, has eigenvalues that rounding fixes to 3e-7 only: Newton's
steps there stay that large, at residuals 1e-5 of the floor.) The norms come from the
Jacobian Newton factors anyway (for the chord step, from the point it reuses).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .errors import InvalidInputError
from .linalg import (
    BorderedFactorization,
    Factorization,
    StructuredJacobian,
    bordered,
    factor_bordered,
)
from .settings import ContinuationSettings
from .stability import critical_eigenvalues
from .system import System

__all__ = ["StepFailure", "Point", "Corrector"]

_EPS = np.finfo(float).eps
_FLOOR_FACTOR = 100.0
"""Multiple of ``eps * (terms of F)`` below which a residual is rounding (see the module docstring)."""


def _inf_norm(A) -> float:
    """``max_i sum_j |A_ij|`` of a dense or sparse matrix, or ``max|A|`` of a vector."""
    if isinstance(A, StructuredJacobian):
        return A.norm_inf()
    if sp.issparse(A):
        return float(abs(A).sum(axis=1).max()) if A.nnz else 0.0
    A = np.asarray(A)
    if A.size == 0:
        return 0.0
    return float(np.max(np.abs(A).sum(axis=1))) if A.ndim == 2 else float(np.max(np.abs(A)))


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
    jac_norms: tuple[float, float] = field(default=(0.0, 0.0), repr=False)
    border: np.ndarray | None = field(default=None, repr=False)
    tau: np.ndarray | None = field(default=None, repr=False)
    eigenvalues: np.ndarray | None = field(default=None, repr=False)
    data: dict = field(default_factory=dict, repr=False)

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
        self.shifts: tuple[complex, ...] = ()  # critical frequencies i omega seen last (sparse eigenvalues)

    def norm(self, v: np.ndarray) -> float:
        return float(np.sqrt(np.sum(self.weights * v * v)))

    def dot(self, a: np.ndarray, b: np.ndarray) -> float:
        return float(np.sum(self.weights * a * b))

    def jacobian(self, X: np.ndarray):
        """``(F_x, F_p)`` at ``X``; a non-finite Jacobian is a step failure."""
        Fx, Fp = self.system.jacobian(X[:-1], X[-1])
        if isinstance(Fx, StructuredJacobian):
            finite = Fx.finite()
        else:
            finite = bool(np.all(np.isfinite(Fx.data if sp.issparse(Fx) else Fx)))
        if not (finite and np.all(np.isfinite(Fp))):
            raise StepFailure(f"the Jacobian is not finite at p = {X[-1]:.12g}")
        return Fx, Fp

    @staticmethod
    def rounding_floor(X: np.ndarray, jac_norms: tuple[float, float]) -> float:
        """The size below which ``max|F|`` at ``X`` is rounding: ``100 eps (|F_x| |x| + |F_p| |p|)``.

        ``jac_norms`` is ``(||F_x||_inf, ||F_p||_inf)`` near ``X``; see the module docstring.
        """
        fx, fp = jac_norms
        x_size = float(np.max(np.abs(X[:-1]))) if X.size > 1 else 0.0
        return _FLOOR_FACTOR * _EPS * (fx * x_size + fp * abs(float(X[-1])))

    def factor(self, Fx, Fp: np.ndarray, row: np.ndarray, full: bool = False):
        """Factorisation of ``[[F_x, F_p], [row]]`` (counted); ``full`` factors the assembled matrix.

        A :class:`~pathfollow.linalg.StructuredJacobian` ``F_x`` returns its own solver (it counts the
        factorisations it makes, if any), unless ``full``."""
        if isinstance(Fx, StructuredJacobian):
            if not full:
                return Fx.factor(Fp, row)
            self.n_factorizations += 1
            return Fx.factor_full(Fp, row)
        self.n_factorizations += 1
        return Factorization(bordered(Fx, Fp, row)) if full else factor_bordered(Fx, Fp, row)

    def newton(
        self,
        X: np.ndarray,
        row: np.ndarray,
        c: float,
        max_iter: int | None = None,
        chord: Point | None = None,
        guard: bool = True,
    ):
        """Solve ``F(X) = 0, row . X = c`` from ``X``; returns ``(X, iterations, max|F|)``.

        Converged means ``max|F| <= max(newton_tol, rounding floor at X)`` (module docstring)
        and a last correction below ``step_tol`` (or at rounding level), or a residual below the
        rounding floor that did not halve.

        With ``chord``, the first iteration reuses that point's factorisation (its border
        replaced by ``row`` through a rank-one update): one factorisation fewer per step (not for
        a solver whose ``chord`` is False: a structured Jacobian's costs no factorisation).
        Aborts (:class:`StepFailure`) when the residual becomes non-finite, when a correction
        makes it grow (the divergence guard), or after ``max_iter`` iterations. ``guard=False``,
        for solves close to a singular point where Newton converges slowly and need not be
        monotone, drops the guard and accepts a small residual without a small last step.
        """
        cfg = self.settings
        max_iter = max_iter or cfg.max_newton
        r = np.r_[self.system.residual(X[:-1], X[-1]), row @ X - c]
        norm_r = np.max(np.abs(r))
        tol = cfg.newton_tol
        for k in range(1, max_iter + 1):
            if not np.isfinite(norm_r):
                raise StepFailure(f"the residual is not finite near p = {X[-1]:.12g}")
            if k == 1 and chord is not None and chord.lu is not None and getattr(chord.lu, "chord", True):
                dX = _bordered_update_solve(chord, row, -r)
                norms = chord.jac_norms
            else:
                Fx, Fp = self.jacobian(X)
                dX = self.factor(Fx, Fp, row).solve(-r)
                norms = (_inf_norm(Fx), _inf_norm(Fp))
            if not np.all(np.isfinite(dX)):
                raise StepFailure(f"singular corrector matrix near p = {X[-1]:.12g}")
            X = X + dX
            F = self.system.residual(X[:-1], X[-1])
            r = np.r_[F, row @ X - c]
            norm_new = np.max(np.abs(r))
            step, size = np.max(np.abs(dX)), 1 + np.max(np.abs(X))
            small_step = step <= cfg.step_tol * size
            at_roundoff = step <= 1e3 * _EPS * size  # the residual is as small as rounding lets it be
            floor = self.rounding_floor(X, norms) if np.all(np.isfinite(X)) else 0.0
            tol = max(cfg.newton_tol, floor)
            residual_ok = np.max(np.abs(F)) <= tol and np.isfinite(norm_new)
            # below the rounding floor (not merely below newton_tol) a residual that did not halve is rounding
            stalled = np.max(np.abs(F)) <= floor and norm_new > 0.5 * norm_r
            if residual_ok and (small_step or at_roundoff or stalled or not guard):
                return X, k, float(np.max(np.abs(F)))
            if guard and norm_new > norm_r and norm_new > tol and not small_step:
                raise StepFailure(f"Newton diverged (residual grew from {norm_r:.3g} to {norm_new:.3g})")
            norm_r = norm_new
        raise StepFailure(f"Newton did not converge in {max_iter} iterations (residual {norm_r:.3g}, target {tol:.3g})")

    def newton_at_p(self, x: np.ndarray, p: float, max_iter: int | None = None, guard: bool = True):
        """:meth:`newton` at fixed ``p`` from ``x`` (the border row ``e_p``, ``c = p``); returns
        ``(X, iterations, max|F|)``, ``X = (x, p)``."""
        e_p = np.zeros(x.size + 1)
        e_p[-1] = 1.0
        return self.newton(np.r_[x, p], e_p, p, max_iter=max_iter, guard=guard)

    def point(
        self, X: np.ndarray, t_prev: np.ndarray, iterations: int = 0, residual: float | None = None, events: bool = True
    ) -> Point:
        """The point at ``X`` with its tangent oriented like ``t_prev``, and its test data (the events' values
        NaN with ``events=False``: a point that only locates the end of the span, where they are not tested)."""
        n = self.system.n
        Fx, Fp = self.jacobian(X)
        lu = self.factor(Fx, Fp, self.weights * t_prev)
        tau = lu.solve(np.r_[np.zeros(n), 1.0])
        if lu.singular or not np.all(np.isfinite(tau)):
            raise StepFailure(f"the tangent system is singular at p = {X[-1]:.12g}")
        x, p = X[:-1], float(X[-1])
        if residual is None:
            residual = float(np.max(np.abs(self.system.residual(x, p))))
        values = np.array([float(g(x, p)) for g in self.events] if events else np.full(len(self.events), np.nan))
        border = self.weights * t_prev
        return Point(
            X,
            tau / self.norm(tau),
            iterations,
            residual,
            lu.sign,
            lu.logabsdet,
            values,
            lu=lu,
            jac_norms=(_inf_norm(Fx), _inf_norm(Fp)),
            border=border,
            tau=tau,
            eigenvalues=self.eigenvalues(Fx) if self.settings.stability else None,
        )

    def eigenvalues(self, Fx) -> np.ndarray:
        """The eigenvalues of ``F_x`` nearest the imaginary axis (all when dense), rightmost first."""
        if isinstance(Fx, StructuredJacobian):
            Fx = Fx.matrix()
        lam = critical_eigenvalues(Fx, self.settings.n_eigenvalues, self.shifts)
        upper = lam[lam.imag > 0]
        self.shifts = tuple(1j * upper.imag[np.argsort(np.abs(upper.real))[:2]])
        return lam


def _bordered_update_solve(P: Point, row: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Solve ``[[F_x, F_p], [row]] y = b`` with the factorisation of ``[[F_x, F_p], [P.border]]`` at P.

    The matrices differ in the last row only (Sherman-Morrison); ``P.tau`` is the old
    matrix's solution for the last unit vector.
    """
    assert P.lu is not None  # the caller checks
    z = P.lu.solve(b)
    u = row - P.border
    return z - P.tau * (u @ z) / (1.0 + u @ P.tau)
