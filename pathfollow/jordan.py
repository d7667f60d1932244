"""The Jordan-chain system of an exceptional point, real-ified, with exact Jacobians.

Unknowns ``w = (u, v, lam)``; equations ``L u = 0``, ``L v + L_lam u = 0``, ``c^H u = 1``,
``c^H v = 0``. A complex EP of a real family uses ``X = (Re w, Im w)`` (4n + 2 reals, 4n + 4
equations: two free parameters); a real EP uses real ``w`` (2n + 1 unknowns, 2n + 2
equations: one free parameter). Polynomial families whose coefficients CasADi can trace get
the residual and both Jacobians from one CasADi function, built once per family and kind and
cached; other families (sparse, finite-element exports, transcendental ``T``) assemble the
same blocks from the family's derivative matrices.
"""

from __future__ import annotations

import weakref
from collections.abc import Mapping, Sequence

import casadi as ca
import numpy as np
import scipy.sparse as sp

from .casadicall import DenseCall
from .families import Family, PolynomialFamily
from .linalg import real_form

__all__ = ["JordanSystem", "chain_norms", "chain_residual"]

_CACHE: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
_SPARSE = 100  # families of this many degrees of freedom or more get sparse Jacobians


def norm1(A) -> float:
    """1-norm of a dense or sparse matrix."""
    return float(abs(A).sum(axis=0).max()) if sp.issparse(A) else float(np.abs(A).sum(axis=0).max())


class JordanSystem:
    """Residual and Jacobians of the Jordan-chain equations of ``family``.

    Parameters
    ----------
    family : PolynomialFamily, QuadraticFamily or NonlinearFamily
    real : bool
        Real unknowns (a real EP of a real family) instead of complex ones.
    traced : bool
        Use the CasADi function when the family can be traced (default); False assembles the
        blocks from the family's derivative matrices (no function to build: cheaper for a few solves).
    """

    def __init__(self, family: Family, real: bool, traced: bool = True) -> None:
        self.family, self.real, self.n = family, bool(real), family.n
        self.names = tuple(family.params)
        self._casadi: ca.Function | DenseCall | None = None
        self._last: tuple | None = None  # (w, p, block) of the last dense traced evaluation
        if traced:
            per_family = _CACHE.setdefault(family, {})
            if self.real not in per_family:
                per_family[self.real] = _casadi_function(family, self.real)
            self._casadi = per_family[self.real]
        self.backend = "casadi" if self._casadi is not None else "assembled"

    # ----------------------------------------------------------------- packing
    @property
    def size(self) -> int:
        """Number of real unknowns in ``w``."""
        return (2 * self.n + 1) * (1 if self.real else 2)

    def pack(self, u: np.ndarray, v: np.ndarray, lam: complex) -> np.ndarray:
        w = np.concatenate([u, v, [lam]])
        return w.real.astype(float) if self.real else np.concatenate([w.real, w.imag])

    def unpack(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray, complex]:
        n, m = self.n, 2 * self.n + 1
        w = x[:m] if self.real else x[:m] + 1j * x[m : 2 * m]
        return w[:n], w[n : 2 * n], complex(w[2 * n])

    # ----------------------------------------------------------------- evaluation
    def evaluate(self, x: np.ndarray, values: Mapping[str, float], c: np.ndarray, names: Sequence[str]):
        """``(R, J_w, J_p)``: the real residual, its Jacobian in the ``w`` unknowns and its derivatives
        with respect to the parameters ``names`` (columns in that order)."""
        if self._casadi is not None:
            p = np.array([values[k] for k in self.names])
            cc = c.real if self.real else np.r_[c.real, c.imag]
            cols = [self.names.index(k) for k in names]
            if isinstance(self._casadi, DenseCall):  # one dense block [R, J_w, J_p]
                out = self._casadi(x[: self.size], p, cc)
                self._last = (x[: self.size].copy(), p, out)
                return out[:, 0], out[:, 1 : self.size + 1], out[:, self.size + 1 :][:, cols]
            R, Jw, Jp = self._casadi(x[: self.size], p, cc)
            return R.full().ravel(), Jw.sparse().tocsc(), Jp.full()[:, cols]
        return self._assembled(x, values, c, names)

    def _assembled(self, x, values, c, names):
        fam, n = self.family, self.n
        u, v, lam = self.unpack(x)
        L, L1, L2 = fam.matrix(lam, values), fam.dlam(lam, values), fam.dlam2(lam, values)
        ch = c.conj()[None, :]
        r = np.r_[L @ u, L @ v + L1 @ u, ch @ u - 1, ch @ v]
        col = (L1 @ u)[:, None], (L1 @ v + L2 @ u)[:, None]
        if sp.issparse(L):
            A = sp.bmat([[L, None, col[0]], [L1, L, col[1]], [ch, None, None], [None, ch, None]], format="csc")
        else:
            zero = np.zeros((n, n))
            z1, zc = np.zeros((1, n)), np.zeros((1, 1))
            A = np.block([[L, zero, col[0]], [L1, L, col[1]], [ch, z1, zc], [z1, ch, zc]])
        P = np.zeros((2 * n + 2, len(names)), complex)
        for j, k in enumerate(names):
            Lk = fam.dparam(k, lam, values)
            P[: 2 * n, j] = np.r_[Lk @ u, Lk @ v + fam.dlam_dparam(k, lam, values) @ u]
        if self.real:
            return r.real, (A.real if sp.issparse(A) else np.real(A)), P.real
        return np.r_[r.real, r.imag], real_form(A), np.r_[P.real, P.imag]

    def operators(self, x: np.ndarray, values: Mapping[str, float]):
        """``(L, L_lam, L_lamlam u, {name: L_name u})`` at ``x`` (matrices, then vectors; every parameter):
        read off the last evaluation's Jacobian when it was at ``x``, else from the family's matrices."""
        last = self._last_at(x, values)
        if last is not None:
            return last
        fam = self.family
        u, _, lam = self.unpack(x)
        L, L1, L2 = fam.matrix(lam, values), fam.dlam(lam, values), fam.dlam2(lam, values)
        return L, L1, L2 @ u, {k: fam.dparam(k, lam, values) @ u for k in self.names}

    def _last_at(self, x: np.ndarray, values: Mapping[str, float]):
        """:meth:`operators` from the last dense traced evaluation, if it was at ``x`` (else None)."""
        last, n = self._last, self.n
        if last is None or not np.array_equal(last[0], x[: self.size]):
            return None
        if not np.array_equal(last[1], np.array([values[k] for k in self.names])):
            return None
        block = last[2]
        if not self.real:  # (rows: real parts, then imaginary ones)
            block = block[: 2 * n + 2] + 1j * block[2 * n + 2 :]
        J, col, Jp = block[:, 1 : 1 + n], block[:, 1 + 2 * n], block[:, 1 + self.size :]
        L2u = col[n : 2 * n] - J[n : 2 * n] @ self.unpack(x)[1]  # (the lam column: L_lam v + L_lamlam u)
        return J[:n], J[n : 2 * n], L2u, {k: Jp[:n, i] for i, k in enumerate(self.names)}

    def norms(self, x: np.ndarray, values: Mapping[str, float]) -> tuple[float, float]:
        """The scales of :func:`chain_residual` at ``x``."""
        lam, last = self.unpack(x)[2], self._last_at(x, values)
        if last is None:
            return chain_norms(self.family, lam, values)
        return norm1(last[0]), max(norm1(last[1]), abs(lam) * norm1(self.family.dlam2(lam, values)))

    def relative_residual(
        self,
        x: np.ndarray,
        values: Mapping[str, float],
        R: np.ndarray | None = None,
        norms: tuple[float, float] | None = None,
    ) -> float:
        """:func:`chain_residual` at ``x``; from the residual ``R`` of :meth:`evaluate` and the ``norms`` of
        :meth:`norms` when given (no matrix evaluated)."""
        u, v, lam = self.unpack(x)
        n = self.n
        if R is None:
            L, L1 = self.family.matrix(lam, values), self.family.dlam(lam, values)
            chain = np.r_[L @ u, L @ v + L1 @ u]
            norms = chain_norms(self.family, lam, values)
        else:
            m = 2 * n + 2
            chain = R[: 2 * n] if self.real else R[: 2 * n] + 1j * R[m : m + 2 * n]
        assert norms is not None  # (given with R, computed without it)
        return chain_residual(chain[:n], chain[n:], u, v, norms)


def chain_norms(family: Family, lam: complex, values: Mapping[str, float]) -> tuple[float, float]:
    """``(|L|, max(|L_lam|, |lam| |L_lamlam|))`` in 1-norms: the second keeps the chain's second equation
    scaled where ``L_lam`` vanishes at the EP (``lam^2 + c lam + k`` at ``lam = -c/2``)."""
    L1, L2 = family.dlam(lam, values), family.dlam2(lam, values)
    return norm1(family.matrix(lam, values)), max(norm1(L1), abs(lam) * norm1(L2))


def chain_residual(first: np.ndarray, second: np.ndarray, u: np.ndarray, v: np.ndarray, norms) -> float:
    """The Jordan chain's relative residual ``max(|L u| / (|L| |u|), |L v + L' u| / (|L| |v| + |L'| |u|))`` in
    1-norms, from ``first = L u``, ``second = L v + L' u`` and the scales ``norms`` of :func:`chain_norms` (a
    zero over a zero scale, as for ``v = 0`` where ``L_lam`` vanishes, is no residual)."""
    nL, n1 = norms
    nu, nv = np.abs(u).sum(), np.abs(v).sum()
    parts = ((np.abs(first).sum(), nL * nu), (np.abs(second).sum(), nL * nv + n1 * nu))
    return float(max(r / s if s > 0 else (0.0 if r == 0 else np.inf) for r, s in parts))


def _casadi_function(family: Family, real: bool) -> ca.Function | DenseCall | None:
    """``(x, p, c) -> (R, dR/dx, dR/dp)`` for a polynomial family with traceable real coefficients (one dense
    block, called through its buffers, for a small family)."""
    if not isinstance(family, PolynomialFamily):
        return None
    P = ca.SX.sym("p", len(family.params))
    symbols = {k: P[i] for i, k in enumerate(family.params)}
    traced = [coef.symbolic(symbols) for coef in family.coefficients]
    mats = [A for A in traced if A is not None]
    if len(mats) < len(traced):
        return None
    n = family.n
    if real:
        x, c = ca.SX.sym("x", 2 * n + 1), ca.SX.sym("c", n)
        u, v, lam = x[:n], x[n : 2 * n], x[2 * n]
        Lu = sum((lam**j * ca.mtimes(A, u) for j, A in enumerate(mats)), ca.SX.zeros(n))
        Lv = sum((lam**j * ca.mtimes(A, v) for j, A in enumerate(mats)), ca.SX.zeros(n))
        L1u = sum((j * lam ** (j - 1) * ca.mtimes(A, u) for j, A in enumerate(mats) if j), ca.SX.zeros(n))
        R = ca.vertcat(Lu, Lv + L1u, ca.dot(c, u) - 1, ca.dot(c, v))
    else:
        m = 2 * n + 1
        x, c = ca.SX.sym("x", 2 * m), ca.SX.sym("c", 2 * n)
        ur, vr, lr = x[:n], x[n : 2 * n], x[2 * n]
        ui, vi, li = x[m : m + n], x[m + n : m + 2 * n], x[m + 2 * n]
        cr, ci = c[:n], c[n:]
        powers = [(ca.SX(1), ca.SX(0))]
        for _ in range(len(mats)):
            a, b = powers[-1]
            powers.append((a * lr - b * li, a * li + b * lr))

        def apply(coeffs, yr, yi):  # sum_j coeffs[j] * lam^k(j) * A_j y, complex as pairs
            re, im = ca.SX.zeros(n), ca.SX.zeros(n)
            for j, A in enumerate(mats):
                factor, k = coeffs(j)
                if factor == 0:
                    continue
                pr, pi = powers[k]
                Ar, Ai = ca.mtimes(A, yr), ca.mtimes(A, yi)
                re += factor * (pr * Ar - pi * Ai)
                im += factor * (pr * Ai + pi * Ar)
            return re, im

        Lu = apply(lambda j: (1, j), ur, ui)
        Lv = apply(lambda j: (1, j), vr, vi)
        L1u = apply(lambda j: (j, max(j - 1, 0)), ur, ui)
        R = ca.vertcat(  # (Re r, Im r), as in the assembled system
            Lu[0],
            Lv[0] + L1u[0],
            ca.dot(cr, ur) + ca.dot(ci, ui) - 1,
            ca.dot(cr, vr) + ca.dot(ci, vi),
            Lu[1],
            Lv[1] + L1u[1],
            ca.dot(cr, ui) - ca.dot(ci, ur),
            ca.dot(cr, vi) - ca.dot(ci, vr),
        )
    outputs = [R, ca.jacobian(R, x), ca.jacobian(R, P)]
    if n < _SPARSE:
        return DenseCall(ca.Function("jordan", [x, P, c], [ca.horzcat(*outputs)]))
    return ca.Function("jordan", [x, P, c], outputs)
