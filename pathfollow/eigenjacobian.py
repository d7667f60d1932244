"""The Jacobian of the real-ified eigenpair system of a sparse family, solved through a complex LU of ``L``.

In ``x = (Re u, Im u, Re lam, Im lam)`` the Jacobian is the real form of ``[[L, L_lam u], [w c^H, 0]]``,
and the continuation engine borders it with ``F_p`` and a tangent row: ``K = [[R(L), A, F_p], [C, 0, 0],
[row]]``, of size ``2n + 3``. Assembled, its two dense rows (the normalisation) and two dense columns
(``L_lam u``) fill a sparse LU once ``L`` is singular to rounding, as it is at every converged point:
partial pivoting takes a dense row wherever ``L``'s pivot is small, and at 20,000 DOF the LU of a rotor's
``K`` outgrew 24 GB. So ``K`` is solved from the LU of ``L_s = L + delta L_lam`` alone, ``n x n``
and complex, with the pattern of ``L`` (LAPACK's band LU where the pattern has a narrow band,
:class:`~pathfollow.band.Band`): ``delta = 1e-7 |lam|`` (off the axes) moves ``L_s`` off the
eigenvalue, ``P = diag(R(L_s), D) + W Z^T`` (six columns: ``A``, ``F_p`` and the last three rows; ``D``
the sizes of those rows, so that Woodbury's small matrix ``S`` does not mix 1 with the model's units) is
``K + R(delta L_lam)``, and :class:`~pathfollow.linalg.LowRankUpdate` solves with ``P`` by
Woodbury and refines against ``K`` (GMRES where another eigenvalue lies within a few ``delta``).
``det R(L_s) = |det L_s|^2 > 0``, so ``det P`` has the sign of ``S``: that of ``det K`` unless another
eigenvalue lies within about ``|delta|``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .band import BandLU
from .linalg import Factorization, LowRankUpdate, StructuredJacobian

__all__ = ["EigenJacobian"]

SHIFT = 1e-7 * np.exp(0.3j)
"""``delta / |lam|`` (off the real and imaginary axes, where the other eigenvalues of real and gyroscopic
families lie): a contraction of about ``|delta| / gap`` per refinement, and ``L_s`` no worse conditioned
than ``1 / |delta|`` in the eigenvector's direction, which the border removes."""


class EigenJacobian(StructuredJacobian):
    """``F_x`` of the eigenpair system at ``(u, lam)`` from ``L``, ``L_lam`` (sparse), ``a = L_lam u`` and
    the weighted normalisation vector ``c`` (rows ``Re/Im c^H u``)."""

    def __init__(self, L, L_lam, a: np.ndarray, c: np.ndarray, lam: complex, banded=None) -> None:
        self.L, self.L_lam = sp.csr_matrix(L, dtype=complex), sp.csr_matrix(L_lam, dtype=complex)
        self.a, self.c, self.lam, self.banded = a, c, lam, banded  # (banded: a Band and L, L_lam's entries on it)
        self.n = n = L.shape[0]
        self.shape = (2 * n + 2, 2 * n + 2)
        L_abs = abs(self.L.real) + abs(self.L.imag)
        self._row_sums = np.asarray(L_abs.sum(axis=1)).ravel() + np.abs(a.real) + np.abs(a.imag)
        self._LH: sp.csr_matrix | None = None  # (L^H, for transposed solves)

    def matrix(self):
        """The real form ``[[Re L, -Im L, Re a, -Im a], [Im L, Re L, Im a, Re a], [c rows]]``, sparse."""
        n, c, a = self.n, self.c, self.a
        L = self.L.tocoo()
        i, j, v = L.row, L.col, L.data
        dense_rows, idx = np.arange(2 * n), np.arange(n)
        last, next_ = np.full(2 * n, 2 * n), np.full(2 * n, 2 * n + 1)
        rows = np.concatenate([i, i, i + n, i + n, dense_rows, dense_rows, last, next_])
        cols = np.concatenate([j, j + n, j, j + n, last, next_, np.r_[idx, idx + n], np.r_[idx, idx + n]])
        data = np.concatenate(
            [
                v.real,
                -v.imag,
                v.imag,
                v.real,
                np.r_[a.real, a.imag],
                np.r_[-a.imag, a.real],
                np.r_[c.real, c.imag],
                np.r_[-c.imag, c.real],
            ]
        )
        return sp.csc_matrix((data, (rows, cols)), shape=self.shape)

    def norm_inf(self) -> float:
        return float(max(np.max(self._row_sums, initial=0.0), np.sum(np.abs(self.c.real) + np.abs(self.c.imag))))

    def finite(self) -> bool:
        return bool(np.all(np.isfinite(self.L.data)) and np.all(np.isfinite(self.a)) and np.isfinite(self.lam))

    def factor(self, Fp: np.ndarray, row: np.ndarray) -> LowRankUpdate:
        """The solver of ``K = [[F_x, Fp], [row]]`` (module docstring), with transposed solves and ``rcond``."""
        n, a, c = self.n, self.a, self.c
        N = 2 * n + 3
        if np.any(Fp[2 * n :]):
            raise ValueError("the normalisation rows do not depend on p: F_p's last two entries must be zero")
        lam_norm = float(abs(self.L_lam).sum(axis=1).max()) if self.L_lam.nnz else 0.0
        scale = abs(self.lam) or (self.norm_inf() / lam_norm if lam_norm > 0 else 1.0)
        delta = SHIFT * scale
        lu: BandLU | Factorization = (
            self.banded[0].factor(self.banded[1], np.array([1.0, delta]), n)
            if self.banded is not None
            else Factorization((self.L + delta * self.L_lam).tocsc())
        )
        b = Fp[:n] + 1j * Fp[n : 2 * n]
        rows = np.array([np.r_[c.real, c.imag, 0.0, 0.0, 0.0], np.r_[-c.imag, c.real, 0.0, 0.0, 0.0], row])
        beta = np.max(np.abs(rows), axis=1)
        beta[beta == 0] = 1.0

        def B_solve(r: np.ndarray, transpose: bool = False) -> np.ndarray:
            top = r[:n] + 1j * r[n : 2 * n]
            # (R(A)^T = R(A^H), and A^H y = x is y = conj(A^-T conj(x)))
            solve = (lambda x: lu.solve(x.conj(), transpose=True).conj()) if transpose else lu.solve
            if r.ndim == 1:
                y = solve(top)
            else:  # (columns with a top part only: the border columns' tails are unit vectors)
                y, used = np.zeros_like(top), np.flatnonzero(np.any(top != 0, axis=0))
                y[:, used] = solve(top[:, used]) if used.size else 0
            tail = r[2 * n :] / (beta if r.ndim == 1 else beta[:, None])
            return np.concatenate([y.real, y.imag, tail])

        def K_apply(z: np.ndarray, transpose: bool = False) -> np.ndarray:
            x = z[:n] + 1j * z[n : 2 * n]
            if not transpose:
                top = self.L @ x + a * complex(z[2 * n], z[2 * n + 1]) + b * z[2 * n + 2]
                s = np.vdot(c, x)
                return np.concatenate([top.real, top.imag, [s.real, s.imag, row @ z]])
            if self._LH is None:
                self._LH = self.L.conj().T.tocsr()
            LH = self._LH
            X = LH @ x + c * complex(z[2 * n], z[2 * n + 1])
            la, q = np.vdot(a, x), np.vdot(b, x).real
            return np.concatenate([X.real, X.imag, [la.real, la.imag, q]]) + z[2 * n + 2] * row

        W, Z = np.zeros((N, 6)), np.zeros((N, 6))
        W[:n, 0], W[n : 2 * n, 0] = a.real, a.imag  # (the columns of Re lam, Im lam and p)
        W[:n, 1], W[n : 2 * n, 1] = -a.imag, a.real
        W[: 2 * n, 2] = Fp[: 2 * n]
        W[2 * n :, 3:], Z[2 * n :, :3] = np.diag(beta), np.eye(3)
        Z[:, 3:] = (rows - np.diag(beta) @ np.eye(3, N, 2 * n)).T / beta  # (the last rows, less B's, over beta)
        norm_K = max(
            float(np.max(self._row_sums + np.maximum(np.abs(Fp[:n]), np.abs(Fp[n : 2 * n])), initial=0.0)),
            self.norm_inf(),
            float(np.sum(np.abs(row))),
        )
        # B^{-1} W from two complex solves: the columns of Re lam and Im lam are R(L_s)^{-1} of a and i a
        ya, yb = lu.solve(np.column_stack([a, b])).T
        Y = np.zeros((N, 6))
        for k, y in enumerate((ya, 1j * ya, yb)):
            Y[:n, k], Y[n : 2 * n, k] = y.real, y.imag
        Y[2 * n :, 3:] = np.eye(3)
        B_sign = 0.0 if lu.singular else 1.0
        return LowRankUpdate(
            B_solve,
            B_sign,
            2 * lu.logabsdet + float(np.sum(np.log(beta))),
            W,
            Z,
            K_apply,
            norm_K,
            transposable=True,
            approximate=True,
            Y=Y,
        )

    factor_full = factor
