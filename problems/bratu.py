"""The Bratu-Gelfand problem ``Laplace(u) + p exp(u) = 0`` on the unit interval or square, ``u = 0`` on the boundary.

Second-order finite differences on ``n`` interior nodes per direction (mesh width
``h = 1 / (n + 1)``). The continuous 1-D problem has its fold at ``p* = 3.513830719125...``;
the 2-D one at ``p* = 6.808124...``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

__all__ = ["Bratu", "bratu", "FOLD_1D"]

FOLD_1D = 3.513830719125162
"""Fold of the continuous 1-D problem: the maximum over ``theta`` of ``theta^2 / (2 cosh^2(theta / 4))``."""


@dataclass(frozen=True)
class Bratu:
    """The discretised problem: ``F(u, p) = A u + p exp(u)`` with sparse ``A``.

    Attributes
    ----------
    A : scipy.sparse.csr_matrix
        The discrete Laplacian with Dirichlet conditions.
    n : int
        Interior nodes per direction; the system has ``n ** dim`` unknowns.
    dim : int
        1 (interval) or 2 (square).
    """

    A: sp.csr_matrix
    n: int
    dim: int

    @property
    def size(self) -> int:
        return self.A.shape[0]

    def F(self, u: np.ndarray, p: float) -> np.ndarray:
        return self.A @ u + p * np.exp(u)

    def jac(self, u: np.ndarray, p: float):
        """``(F_u, F_p)``, ``F_u`` sparse."""
        e = np.exp(u)
        return (self.A + sp.diags(p * e)).tocsc(), e

    def dense_F(self):
        """``F`` written with a dense matrix, so that CasADi can trace it (small ``n`` only)."""
        A = self.A.toarray()
        return lambda u, p: A @ u + p * np.exp(u)

    @property
    def x0(self) -> np.ndarray:
        """The trivial solution at ``p = 0``."""
        return np.zeros(self.size)


def bratu(n: int, dim: int = 1) -> Bratu:
    """Bratu's problem on ``n`` interior nodes per direction in ``dim`` = 1 or 2 dimensions."""
    if dim not in (1, 2) or n < 1:
        raise ValueError(f"need n >= 1 and dim in (1, 2), got n={n}, dim={dim}")
    h = 1.0 / (n + 1)
    L = sp.diags([1.0, -2.0, 1.0], [-1, 0, 1], shape=(n, n)) / h**2
    if dim == 2:
        I = sp.identity(n)
        L = sp.kron(L, I) + sp.kron(I, L)
    return Bratu(sp.csr_matrix(L), n, dim)
