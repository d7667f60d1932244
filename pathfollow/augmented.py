"""Minimally augmented systems of folds and Hopf points, and the stability of equilibria.

An equilibrium ``F(x, P) = 0`` has a fold where ``A = F_x`` is singular and a Hopf point where
``A - i omega I`` is, for some ``omega > 0``. Following Govaerts (*Numerical methods for
bifurcations of dynamical equilibria*, SIAM 2000, ch. 4) and MatCont, singularity is one scalar
equation: with borders ``b, c`` the bordered matrix

    M = [[A - i omega I, b], [c^H, 0]],     M [v; g] = [0; 1],     M^H [w; h] = [0; 1],

is nonsingular near the point and ``g`` vanishes exactly where ``A - i omega I`` is singular
(``v``, ``w`` are then its right and left null vectors). Its derivatives cost one more solve:
``g_z = -w^H A_z v`` for any unknown or parameter ``z`` and ``g_omega = i w^H v``, with
``w^H A_z v`` the gradient of one scalar (:meth:`Derivatives.gradient`). A fold is the real
case (``omega = 0``, one real equation), a Hopf point the complex one (two real equations, one
unknown ``omega`` more). The borders are refreshed to the latest null vectors as a curve is
followed, so ``M`` stays well conditioned; ``g = 0`` does not depend on them.

Linear algebra of a Newton step
-------------------------------
The residual needs one LU of ``M`` per point (:meth:`Augmented.evaluate`); the Jacobian
(:meth:`Augmented.linearization`) is handed to the engine as a
:class:`~pathfollow.linalg.StructuredJacobian` that solves the engine's bordered matrix
``K = [[J_y, J_q], [row]]`` (``J_y`` the Jacobian in the unknowns, ``J_q`` the derivative in the
continuation parameter, ``row`` the arclength equation) without factoring it:

* fold (:class:`FoldJacobian`): ``K = [[A, F_p, F_q], [g_x, g_p, g_q], [row]]`` and ``M`` share the
  block ``A``; ``K`` is ``M`` (with a unit added for the last row) with its border column replaced by
  ``F_p`` and ``F_q``, its border row by the ``g`` row and the arclength row: a change of rank four, so
  ``K``'s solves are one solve with ``M``'s LU and a 4 x 4 dense system (Woodbury,
  :class:`~pathfollow.linalg.LowRankUpdate`), and ``det K = det M det S``. ``A`` itself is singular at a
  fold: ``M`` is the matrix to eliminate with, not ``A``.
* Hopf (:class:`HopfJacobian`): ``K`` is real with the block ``A``, ``M`` is complex with the block
  ``A - i omega I``. They differ by ``i omega I``, of full rank, so ``M``'s LU cannot give ``K``'s solves
  by any low-rank update (the inverse of ``K`` is a function of ``A`` with a pole at 0, those from ``M``'s
  LU and its conjugate have poles at ``+-i omega`` only). The one LU per Newton step is still ``M``'s
  (the residual needs it); a sparse ``K`` is solved by GMRES preconditioned with an LU of ``K`` kept from
  an earlier point (:class:`~pathfollow.linalg.KrylovSolve`), refactored only when GMRES needs more than
  a dozen iterations (about every fourth point on the Brusselator grid). A preconditioned solve gives no
  determinant: the curves do not detect branch points (:mod:`pathfollow.codim2` explains why none are
  wanted). A dense ``K`` (``n < 100``) is factored: that costs less than GMRES's Python overhead.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import scipy.sparse as sp

from .derivatives import Derivatives
from .linalg import (
    BORDERED_ORDERING,
    Factorization,
    KeptFactorization,
    KrylovSolve,
    LowRankUpdate,
    StructuredJacobian,
    bordered,
    bordered_singular,
)

__all__ = ["Augmented", "Evaluation", "FoldJacobian", "HopfJacobian"]


def _row_sums(A) -> np.ndarray:
    """``sum_j |A_ij|`` per row of a dense or sparse matrix."""
    return np.asarray(abs(A).sum(axis=1)).ravel() if sp.issparse(A) else np.abs(A).sum(axis=1)


@dataclass(eq=False)
class Evaluation:
    """The augmented system at one point: ``x``, ``P``, ``omega``, the state residual ``F``, ``Fx``, ``FP``, the
    bordered matrix ``M`` (borders ``b``, ``c``) and its LU, and ``g``, ``v``, ``w``."""

    x: np.ndarray
    P: np.ndarray
    omega: float
    F: np.ndarray
    Fx: Any  # ndarray or scipy.sparse matrix
    FP: np.ndarray
    M: object
    lu: Factorization
    g: complex
    v: np.ndarray
    w: np.ndarray
    vg: np.ndarray  # M^{-1} e_last = [v; g]
    b: np.ndarray
    c: np.ndarray


class FoldJacobian(StructuredJacobian):
    """``J_y = [[A, F_p], [g_x, g_p]]`` of a fold system, whose bordered matrices are solved with the LU of
    ``M = [[A, b], [c^T, 0]]`` (module docstring)."""

    def __init__(self, ev: Evaluation, Fp: np.ndarray, G: np.ndarray, counter: KeptFactorization) -> None:
        self.ev, self.Fp, self.G, self.b, self.c, self.counter = ev, Fp, G, ev.b, ev.c, counter
        self.n = ev.x.size
        self.shape = (self.n + 1, self.n + 1)
        self._top_sums = _row_sums(ev.Fx) + np.abs(Fp)

    def matrix(self):
        Fx = self.ev.Fx
        if sp.issparse(Fx):
            return sp.bmat(
                [[Fx, self.Fp[:, None]], [sp.csr_matrix(self.G[None, :-1]), self.G[-1:, None]]], format="csc"
            )
        return np.block([[Fx, self.Fp[:, None]], [self.G[None, :]]])

    def norm_inf(self) -> float:
        return float(max(np.max(self._top_sums, initial=0.0), np.sum(np.abs(self.G))))

    def finite(self) -> bool:
        Fx = self.ev.Fx
        values = Fx.data if sp.issparse(Fx) else Fx
        return bool(np.all(np.isfinite(values)) and np.all(np.isfinite(self.Fp)) and np.all(np.isfinite(self.G)))

    def factor(self, Jq: np.ndarray, row: np.ndarray) -> LowRankUpdate:
        """``K = [[A, F_p, Jq_x], [G, Jq_g], [row]]`` as ``diag(M, 1) + W Z^T`` with ``W = [U, E]``, ``Z = [E, V]``:
        ``E`` the last two unit vectors, ``U`` the new border columns less ``M``'s (``F_p - b``, ``Jq_x``), ``V``
        the new last rows less ``diag(M, 1)``'s (``G - [c, 0]``, ``row - e_last``)."""
        n, ev = self.n, self.ev
        N = n + 2
        U = np.zeros((N, 2))
        U[:n, 0], U[:n, 1] = self.Fp - self.b, Jq[:n]
        V = np.zeros((N, 2))
        V[:, 0] = np.r_[self.G[:n] - self.c, self.G[n], Jq[n]]
        V[:, 1] = row
        V[N - 1, 1] -= 1.0
        E = np.zeros((N, 2))
        E[n, 0] = E[n + 1, 1] = 1.0
        lu = ev.lu

        def B_solve(r):  # diag(M, 1)
            return np.concatenate([lu.solve(r[: n + 1]), r[n + 1 :]])

        Fx, Fp, G = ev.Fx, self.Fp, self.G

        def K_apply(z):
            return np.r_[Fx @ z[:n] + Fp * z[n] + Jq[:n] * z[n + 1], G @ z[: n + 1] + Jq[n] * z[n + 1], row @ z]

        norm_K = max(
            float(np.max(self._top_sums + np.abs(Jq[:n]), initial=0.0)),
            float(np.sum(np.abs(G)) + abs(Jq[n])),
            float(np.sum(np.abs(row))),
        )
        return LowRankUpdate(
            B_solve,
            lu.sign,
            lu.logabsdet,
            np.hstack([U, E]),
            np.hstack([E, V]),
            K_apply,
            norm_K,
            lambda: bordered(self.matrix(), Jq, row),
            self.counter,
        )


class HopfJacobian(StructuredJacobian):
    """``J_y = [[A, F_p, 0], [Re g_y], [Im g_y]]`` of a Hopf system, whose bordered matrices are solved by GMRES
    preconditioned with the LU kept in ``kept`` (module docstring)."""

    def __init__(self, ev: Evaluation, Fp: np.ndarray, G: np.ndarray, kept: KeptFactorization) -> None:
        self.ev, self.Fp, self.G, self.kept = ev, Fp, G, kept
        self.n = ev.x.size
        self.shape = (self.n + 2, self.n + 2)
        self._top_sums = _row_sums(ev.Fx) + np.abs(Fp)

    def matrix(self):
        Fx, n = self.ev.Fx, self.n
        if sp.issparse(Fx):
            top = sp.hstack([Fx, sp.csc_matrix(self.Fp[:, None]), sp.csc_matrix((n, 1))])
            return sp.vstack([top, sp.csr_matrix(self.G)], format="csc")
        return np.vstack([np.hstack([Fx, self.Fp[:, None], np.zeros((n, 1))]), self.G])

    def norm_inf(self) -> float:
        return float(max(np.max(self._top_sums, initial=0.0), np.max(np.sum(np.abs(self.G), axis=1))))

    def finite(self) -> bool:
        Fx = self.ev.Fx
        values = Fx.data if sp.issparse(Fx) else Fx
        return bool(np.all(np.isfinite(values)) and np.all(np.isfinite(self.Fp)) and np.all(np.isfinite(self.G)))

    def factor(self, Jq: np.ndarray, row: np.ndarray):
        """GMRES preconditioned with the kept LU when ``A`` is sparse; when dense (``n < 100``) an LU of the
        assembled ``K`` (counted in ``kept.n_lu``): it costs less than the Python overhead of GMRES."""
        n, Fx, Fp, G = self.n, self.ev.Fx, self.Fp, self.G
        if not sp.issparse(Fx):
            self.kept.n_lu += 1
            return Factorization(bordered(self.matrix(), Jq, row))

        def K_apply(z):
            return np.r_[Fx @ z[:n] + Fp * z[n] + Jq[:n] * z[n + 2], G @ z[: n + 2] + Jq[n:] * z[n + 2], row @ z]

        norm_K = max(
            float(np.max(self._top_sums + np.abs(Jq[:n]), initial=0.0)),
            float(np.max(np.sum(np.abs(G), axis=1) + np.abs(Jq[n:]))),
            float(np.sum(np.abs(row))),
        )
        return KrylovSolve(K_apply, norm_K, lambda: bordered(self.matrix(), Jq, row), self.kept)


class Augmented:
    """The minimally augmented system of a fold (``kind="fold"``) or a Hopf point (``"hopf"``).

    Unknowns ``y = (x, P[free], omega)`` (``omega`` for Hopf only), one free parameter; the other parameters
    are given. ``n_lu`` counts the LUs of ``M`` made by :meth:`evaluate`; ``kept`` holds the LU that preconditions
    the Hopf Jacobian's solves (with its own count).
    """

    def __init__(self, derivs: Derivatives, kind: str, free: Sequence[int], v: np.ndarray, w: np.ndarray) -> None:
        self.derivs, self.kind, self.free = derivs, kind, tuple(free)
        if len(self.free) != 1:
            raise ValueError(f"an augmented system has one free parameter, got {len(self.free)}")
        self.n = derivs.n
        self.n_lu = 0
        self.kept = KeptFactorization()
        self.version = 0
        self.set_borders(v, w)

    def set_borders(self, v: np.ndarray, w: np.ndarray) -> None:
        """Borders ``c = v``, ``b = w`` (unit): the null vectors at the latest point. ``version`` counts the
        changes (an evaluation belongs to the borders it was made with)."""
        self.c, self.b = v / np.linalg.norm(v), w / np.linalg.norm(w)
        if self.kind == "fold":
            self.c, self.b = np.real(self.c), np.real(self.b)
        self.version += 1

    def split(self, y: np.ndarray, P: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
        """``(x, P, omega)`` from the unknowns and the full parameter vector ``P`` (free entries replaced)."""
        n, P = self.n, np.array(P, dtype=float)
        P[list(self.free)] = y[n : n + len(self.free)]
        return y[:n], P, (float(y[-1]) if self.kind == "hopf" else 0.0)

    def matrix(self, A, omega: float):
        """``M = [[A - i omega I, b], [c^H, 0]]`` (``omega`` ignored for a fold)."""
        n = self.n
        if self.kind == "hopf":
            A = A - 1j * omega * (sp.identity(n, format="csc") if sp.issparse(A) else np.eye(n))
        return bordered_singular(A, self.b, self.c)

    def _solve_bordered(self, M):
        lu = Factorization(M, BORDERED_ORDERING)
        self.n_lu += 1
        e = np.zeros(self.n + 1, dtype=M.dtype)
        e[-1] = 1.0
        vg = lu.solve(e)
        wh = np.conj(lu.solve(e, transpose=True))  # M^H z = e  <=>  M^T conj(z) = e
        g = vg[-1] if self.kind == "hopf" else float(np.real(vg[-1]))
        return lu, vg, g, vg[: self.n], wh[: self.n]

    def bordered(self, x: np.ndarray, P: np.ndarray, omega: float, A=None):
        """``(g, v, w)`` at ``(x, P, omega)`` (``A = F_x`` there, if known)."""
        if A is None:
            A = self.derivs.jacobian(x, P)[0]
        return self._solve_bordered(self.matrix(A, omega))[2:]

    def evaluate(self, y: np.ndarray, P: np.ndarray) -> Evaluation:
        """Everything at ``y`` that the residual and the Jacobian share: one CasADi call and one LU of ``M``."""
        x, P, omega = self.split(y, P)
        F, Fx, FP = self.derivs.linearization(x, P)
        M = self.matrix(Fx, omega)
        lu, vg, g, v, w = self._solve_bordered(M)
        return Evaluation(x, P, omega, F, Fx, FP, M, lu, g, v, w, vg, self.b, self.c)

    def residual_of(self, ev: Evaluation) -> np.ndarray:
        extra = [ev.g.real, ev.g.imag] if self.kind == "hopf" else [ev.g]
        return np.r_[ev.F, extra]

    def residual(self, y: np.ndarray, P: np.ndarray) -> np.ndarray:
        return self.residual_of(self.evaluate(y, P))

    def linearization(self, ev: Evaluation, others: Sequence[int] = ()):
        """``(J_y, J_others)`` at ``ev``: the Jacobian in the unknowns as a :class:`FoldJacobian` or
        :class:`HopfJacobian` (``.matrix()`` assembles it), the derivatives in the parameters ``others``."""
        gx, gP = self.derivs.gradient(ev.x, ev.P, ev.w, ev.v)  # of w^H F_x v: g_z = -w^H A_z v
        free, others = list(self.free), list(others)
        row, row_others = -np.r_[gx, gP[free]], -gP[others]
        Fp = ev.FP[:, free[0]]
        if self.kind == "hopf":
            row = np.r_[row, 1j * np.vdot(ev.w, ev.v)]  # g_omega = i w^H v
            G, G_others = np.array([row.real, row.imag]), np.array([row_others.real, row_others.imag])
            J: FoldJacobian | HopfJacobian = HopfJacobian(ev, Fp, G, self.kept)
        else:
            G, G_others = np.real(row)[None, :], np.real(row_others)[None, :]
            J = FoldJacobian(ev, Fp, G[0], self.kept)
        return J, np.vstack([ev.FP[:, others], G_others])

    def jacobian(self, y: np.ndarray, P: np.ndarray, others: Sequence[int] = ()):
        """``(J, J_others, (g, v, w))``: the Jacobian in the unknowns ``y`` (assembled), the derivatives in the
        parameters ``others`` and the bordered solution at ``y``."""
        ev = self.evaluate(y, P)
        J, J_others = self.linearization(ev, others)
        return J.matrix(), J_others, (ev.g, ev.v, ev.w)
