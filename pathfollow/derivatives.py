"""Derivatives of a vector field ``F(x, *params)`` beyond its Jacobian, for bifurcation analysis.

Normal-form coefficients and the Jacobians of minimally augmented systems need the
multilinear forms of ``F`` at a point — ``B(u, v) = D_x^2 F [u, v]``, ``C(u, v, w) = D_x^3 F
[u, v, w]``, and the fourth and fifth ``D``, ``E`` (the second Lyapunov coefficient) — and the gradient of ``w^H F_x
v`` in ``(x, params)``. When ``F`` can be traced
by CasADi (numpy arithmetic on its arguments) every one is exact: forward-mode directional
derivatives (``jtimes``) for the forms and one reverse sweep for the gradient, functions
built once per kind. Otherwise they are central differences of ``F`` (accuracy about
``eps^(1/2)`` for ``B`` and less for ``C``), and :attr:`exact` says so. Complex arguments
are split into real and imaginary parts by multilinearity (CasADi has no complex type).
"""

from __future__ import annotations

import itertools
import warnings
from collections.abc import Callable

import casadi as ca
import numpy as np
import scipy.sparse as sp

__all__ = ["Derivatives"]

_SPARSE = 100  # systems of this many unknowns or more get sparse Jacobians


class Derivatives:
    """Residual, Jacobians and multilinear forms of ``F(x, *params)`` (``k`` real parameters).

    Parameters
    ----------
    F : callable
        ``F(x, p_1, ..., p_k) -> n residuals``.
    n, k : int
        Number of unknowns and of parameters.
    """

    def __init__(self, F: Callable, n: int, k: int) -> None:
        self.F, self.n, self.k = F, n, k
        self._x, self._P = ca.SX.sym("x", n), ca.SX.sym("P", k)
        self._expr = self._trace()
        self.exact = self._expr is not None
        self._functions: dict[str, ca.Function] = {}
        self.n_evaluations = 0

    def _trace(self):
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                out = self.F(self._x, *(self._P[i] for i in range(self.k)))
                if isinstance(out, (list, tuple, np.ndarray)):
                    out = ca.vertcat(*np.asarray(out, dtype=object).ravel().tolist())
                if not isinstance(out, (ca.SX, ca.DM)) or out.numel() != self.n:
                    return None
                return ca.vec(ca.SX(out))
        except Exception:  # not traceable: finite differences
            return None

    def _function(self, name: str) -> ca.Function:
        if name not in self._functions:
            x, P, F = self._x, self._P, self._expr
            u, v, w = (ca.SX.sym(s, self.n) for s in "uvw")
            if name == "jac":
                out, args = [F, ca.jacobian(F, x), ca.jacobian(F, P)], [x, P]
            elif name == "B":
                out, args = [ca.jtimes(ca.jtimes(F, x, v), x, u)], [x, P, u, v]
            elif name in ("C", "D", "E"):  # third, fourth and fifth derivatives: nested directional derivatives
                vectors = [ca.SX.sym(f"d{i}", self.n) for i in range("CDE".index(name) + 3)]
                expr = F
                for d in vectors:
                    expr = ca.jtimes(expr, x, d)
                out, args = [expr], [x, P, *vectors]
            else:  # "grad": the gradient of w^T F_x v in (x, P)
                s = ca.dot(w, ca.jtimes(F, x, v))
                out, args = [ca.gradient(s, x), ca.gradient(s, P)], [x, P, w, v]
            self._functions[name] = ca.Function(f"F_{name}", args, out)
        return self._functions[name]

    # ----------------------------------------------------------------- evaluation
    def residual(self, x: np.ndarray, P: np.ndarray) -> np.ndarray:
        self.n_evaluations += 1
        with np.errstate(all="ignore"):
            return np.asarray(self.F(x, *P), dtype=float).reshape(self.n)

    def jacobian(self, x: np.ndarray, P: np.ndarray):
        """``(F_x, F_P)``: ``F_x`` dense, or sparse CSC for ``n >= 100``; ``F_P`` of shape ``(n, k)``."""
        return self.linearization(x, P)[1:]

    def linearization(self, x: np.ndarray, P: np.ndarray):
        """``(F, F_x, F_P)`` at once (one CasADi call when exact)."""
        if self.exact:
            F, Fx, FP = self._function("jac")(x, P)
            return np.asarray(F).ravel(), (Fx.sparse().tocsc() if self.n >= _SPARSE else Fx.full()), FP.full()
        F = self.residual(x, P)
        Fx = _fd_jacobian(lambda y: self.residual(y, P), x)
        return F, (sp.csc_matrix(Fx) if self.n >= _SPARSE else Fx), _fd_jacobian(lambda Q: self.residual(x, Q), P)

    def B(self, x, P, u: np.ndarray, v: np.ndarray) -> np.ndarray:
        """``D_x^2 F(x) [u, v]`` (complex arguments allowed)."""
        return _complex_multilinear(lambda *a: self._real_form("B", x, P, *a), (u, v))

    def C(self, x, P, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        """``D_x^3 F(x) [u, v, w]`` (complex arguments allowed)."""
        return _complex_multilinear(lambda *a: self._real_form("C", x, P, *a), (u, v, w))

    def D(self, x, P, *vectors: np.ndarray) -> np.ndarray:
        """``D_x^4 F(x) [v1, ..., v4]`` (complex arguments allowed)."""
        return _complex_multilinear(lambda *a: self._real_form("D", x, P, *a), vectors)

    def E(self, x, P, *vectors: np.ndarray) -> np.ndarray:
        """``D_x^5 F(x) [v1, ..., v5]`` (complex arguments allowed)."""
        return _complex_multilinear(lambda *a: self._real_form("E", x, P, *a), vectors)

    def gradient(self, x, P, w: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Gradients in ``x`` and in ``P`` of ``w^H F_x(x, P) v`` (complex for complex ``w``, ``v``)."""
        parts = []
        for (a, ca_), (b, cb) in itertools.product(_parts(np.conj(w)), _parts(v)):
            gx, gP = self._real_gradient(x, P, a, b)
            parts.append((ca_ * cb, gx, gP))
        gx = sum(c * g for c, g, _ in parts)
        gP = sum(c * g for c, _, g in parts)
        return gx, gP

    def _real_form(self, name: str, x, P, *vectors) -> np.ndarray:
        if self.exact:
            return np.asarray(self._function(name)(x, P, *vectors)).ravel()
        return _fd_form(lambda z: self.residual(z, P), x, vectors)

    def _real_gradient(self, x, P, w, v):
        if self.exact:
            gx, gP = self._function("grad")(x, P, w, v)
            return np.asarray(gx).ravel(), np.asarray(gP).ravel()
        f = lambda z, Q: np.atleast_1d(w @ _fd_form(lambda y: self.residual(y, Q), z, (v,)))
        return _fd_jacobian(lambda z: f(z, P), x).ravel(), _fd_jacobian(lambda Q: f(x, Q), P).ravel()


def _parts(z: np.ndarray):
    """``z`` as ``[(real vector, coefficient)]``: one part when real, two (real, 1j imaginary) otherwise."""
    z = np.asarray(z)
    if not np.iscomplexobj(z) or not np.any(z.imag):
        return [(np.real(z).astype(float), 1.0)]
    return [(z.real.copy(), 1.0), (z.imag.copy(), 1j)]


def _complex_multilinear(form: Callable, vectors) -> np.ndarray:
    """A real multilinear form applied to complex vectors, by expanding every argument into its parts."""
    total = 0.0
    for combo in itertools.product(*(_parts(v) for v in vectors)):
        coefficient = np.prod([c for _, c in combo])
        total = total + coefficient * form(*(a for a, _ in combo))
    return np.asarray(total)


def _fd_jacobian(f: Callable, z: np.ndarray) -> np.ndarray:
    """Central differences of ``f`` in every entry of ``z``."""
    columns = []
    for i in range(len(z)):
        e = np.zeros(len(z))
        e[i] = np.finfo(float).eps ** (1 / 3) * max(1.0, abs(z[i]))
        columns.append((f(z + e) - f(z - e)) / (2 * e[i]))
    return np.column_stack(columns)


def _fd_form(f: Callable, x: np.ndarray, vectors) -> np.ndarray:
    """``D^m f(x)[v_1, ..., v_m]`` by central differences (the polarisation over the corners of a cube)."""
    m = len(vectors)
    h = np.finfo(float).eps ** (1 / (m + 2)) * max(1.0, float(np.max(np.abs(x))))
    total = 0.0
    for signs in itertools.product((1, -1), repeat=m):
        total = total + np.prod(signs) * f(x + h * sum(s * v for s, v in zip(signs, vectors)))
    return np.asarray(total) / (2 * h) ** m
