"""A nonlinear system ``F(x, p) = 0`` with its Jacobians: user-supplied, CasADi or finite differences."""

from __future__ import annotations

import logging
import warnings
from collections.abc import Callable
from typing import Any, cast

import casadi as ca
import networkx as nx
import numpy as np
import scipy.sparse as sp

from .errors import InvalidInputError
from .linalg import StructuredJacobian

__all__ = ["System"]

log = logging.getLogger(__name__)

Residual = Callable[[np.ndarray, float], np.ndarray]
_EPS3 = np.finfo(float).eps ** (1 / 3)


def _trace(F: Residual, n: int) -> ca.Function | None:
    """CasADi function ``(x, p) -> (F, F_x, F_p)`` if ``F`` is traceable with numpy arithmetic."""
    xs, ps = ca.SX.sym("x", n), ca.SX.sym("p")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out = cast(Callable[..., Any], F)(xs, ps)  # called with CasADi symbols to trace it
            if isinstance(out, (list, tuple, np.ndarray)):
                out = ca.vertcat(*np.asarray(out, dtype=object).ravel().tolist())
            if not isinstance(out, (ca.SX, ca.DM)) or out.numel() != n:
                return None
            out = ca.vec(ca.SX(out))
            return ca.Function("F", [xs, ps], [out, ca.jacobian(out, xs), ca.jacobian(out, ps)])
    except Exception:  # any failure to trace means: not traceable, use finite differences
        return None


def _colour_groups(sparsity: sp.csc_matrix) -> list[np.ndarray]:
    """Groups of structurally orthogonal columns (greedy colouring of the column-intersection graph)."""
    S = sparsity.astype(float)
    graph = nx.from_scipy_sparse_array((S.T @ S).tocsr())
    graph.remove_edges_from(nx.selfloop_edges(graph))
    colour = nx.greedy_color(graph, strategy="largest_first")
    groups: dict[int, list[int]] = {}
    for column, c in colour.items():
        groups.setdefault(c, []).append(column)
    return [np.array(sorted(g)) for g in groups.values()]


class System:
    """``F(x, p) = 0`` for ``x`` in R^n and scalar ``p``, with counted evaluations.

    Parameters
    ----------
    F : callable
        ``F(x, p) -> array of n residuals``.
    n : int
        Number of unknowns.
    jac : callable, optional
        ``jac(x, p) -> (F_x, F_p)``; ``F_x`` an ``(n, n)`` array or ``scipy.sparse`` matrix (or a
        :class:`~pathfollow.linalg.StructuredJacobian`, which solves its own bordered matrices).
        Without it the Jacobian is exact through CasADi when ``F`` is traceable (numpy
        arithmetic on its arguments) and central finite differences otherwise.
    jac_sparsity : array or sparse matrix, optional
        Sparsity pattern of ``F_x`` for sparse finite differences (columns grouped by a
        greedy colouring, so a banded Jacobian costs a few residuals, not ``2 n``).
    x_check, p_check : optional
        A point at which a CasADi trace is checked against ``F``; a trace that disagrees is
        discarded in favour of finite differences.

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> system = pf.System(lambda x, p: np.array([x[0] ** 2 - p, x[1] - x[0]]), 2)
    >>> system.jacobian_kind                           # numpy arithmetic: traced by CasADi, exact
    'casadi'
    >>> F_x, F_p = system.jacobian(np.array([2.0, 2.0]), 4.0)
    >>> F_x.tolist(), F_p.tolist()
    ([[4.0, 0.0], [-1.0, 1.0]], [-1.0, 0.0])
    """

    def __init__(self, F: Residual, n: int, jac=None, jac_sparsity=None, x_check=None, p_check=None) -> None:
        self.F, self.n, self._user_jac = F, n, jac
        self.n_residuals = self.n_jacobians = 0
        self._casadi: ca.Function | None = None
        self._pattern = self._groups = None
        if jac_sparsity is not None:
            self._pattern = sp.csc_matrix(jac_sparsity, dtype=bool)
            if self._pattern.shape != (n, n):
                raise InvalidInputError(f"jac_sparsity has shape {self._pattern.shape}; it must be ({n}, {n})")
            self._pattern.sort_indices()
            self._groups = _colour_groups(self._pattern)
        if jac is not None:
            self.jacobian_kind = "user"
        else:
            self._casadi = _trace(F, n)
            if self._casadi is not None and x_check is not None and not self._trace_agrees(x_check, p_check):
                log.warning("the CasADi trace of F disagrees with F at the start; using finite differences")
                self._casadi = None
            if self._casadi is not None:
                self.jacobian_kind = "casadi"
                sparsity = self._casadi.sparsity_out(1)
                self._sparse_casadi = n >= 100 and sparsity.nnz() <= 0.1 * n * n
            else:
                self.jacobian_kind = "finite-difference" + ("" if self._groups is None else " (sparse)")

    def _trace_agrees(self, x, p) -> bool:
        assert self._casadi is not None  # the caller checks
        with np.errstate(all="ignore"):
            reference = self.residual(x, p)
            traced = np.asarray(self._casadi(x, p)[0]).ravel()
        scale = 1.0 + np.max(np.abs(reference), initial=0.0)
        return bool(np.all(np.isfinite(traced)) and np.max(np.abs(traced - reference), initial=0.0) <= 1e-9 * scale)

    def residual(self, x: np.ndarray, p: float) -> np.ndarray:
        """``F(x, p)`` as a float vector of length ``n`` (an error names a wrong size)."""
        self.n_residuals += 1
        with np.errstate(all="ignore"):
            r = np.asarray(self.F(x, p), dtype=float)
        if r.size != self.n:
            raise InvalidInputError(
                f"F returned {r.size} value(s) for {self.n} unknown(s); F(x, p) must return one residual per entry of x"
            )
        return r.reshape(self.n)

    def jacobian(self, x: np.ndarray, p: float):
        """``(F_x, F_p)``: ``F_x`` dense ``(n, n)`` or sparse CSC, ``F_p`` a vector."""
        self.n_jacobians += 1
        with np.errstate(all="ignore"):
            if self._user_jac is not None:
                return self._checked(*self._user_jac(x, p))
            if self._casadi is not None:
                _, fx, fp = self._casadi(x, p)
                fx = fx.sparse().tocsc() if self._sparse_casadi else fx.full()
                return fx, np.asarray(fp.full()).ravel()
            return self._finite_differences(x, p)

    def _checked(self, Fx, Fp):
        n = self.n
        if isinstance(Fx, StructuredJacobian):
            pass  # (it solves its own bordered matrices: see pathfollow.linalg.StructuredJacobian)
        else:
            Fx = Fx.tocsc() if sp.issparse(Fx) else np.asarray(Fx, dtype=float)
        if Fx.shape != (n, n):
            raise InvalidInputError(f"jac returned F_x of shape {Fx.shape}; it must be ({n}, {n})")
        Fp = Fp.toarray() if sp.issparse(Fp) else Fp
        Fp = np.asarray(Fp, dtype=float)
        if Fp.size != n:
            raise InvalidInputError(f"jac returned F_p with {Fp.size} entries; it must have {n}")
        return Fx, Fp.reshape(n)

    def _finite_differences(self, x, p):
        hp = _EPS3 * max(1.0, abs(p))
        Fp = (self.residual(x, p + hp) - self.residual(x, p - hp)) / (2 * hp)
        h = _EPS3 * np.maximum(1.0, np.abs(x))
        if self._groups is None:
            Fx = np.empty((self.n, self.n))
            for j in range(self.n):
                e = np.zeros(self.n)
                e[j] = h[j]
                Fx[:, j] = (self.residual(x + e, p) - self.residual(x - e, p)) / (2 * h[j])
            return Fx, Fp
        rows, cols, vals = [], [], []
        pattern = self._pattern
        for group in self._groups:
            e = np.zeros(self.n)
            e[group] = h[group]
            d = (self.residual(x + e, p) - self.residual(x - e, p)) / 2
            for j in group:
                r = pattern.indices[pattern.indptr[j] : pattern.indptr[j + 1]]
                rows.append(r)
                cols.append(np.full(r.size, j))
                vals.append(d[r] / h[j])
        data = (np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols)))
        return sp.csc_matrix(data, shape=(self.n, self.n)), Fp
