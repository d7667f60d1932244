"""Bordered matrices and their LU factorisations, dense or sparse; the real form of a complex matrix and the
companion linearisation of a matrix polynomial (the shared linear algebra of the eigenvalue code)."""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.csgraph as csgraph
import scipy.sparse.linalg as spla

__all__ = [
    "Factorization",
    "BorderedFactorization",
    "factor_bordered",
    "bordered",
    "bordered_singular",
    "real_form",
    "companion_pencil",
    "companion_shift_invert",
    "companion_matrix",
    "null_vector",
    "least_squares",
    "StructuredJacobian",
    "LowRankUpdate",
    "KeptFactorization",
    "KrylovSolve",
]


BORDERED_ORDERING = "COLAMD"
"""SuperLU's ordering for bordered matrices (a dense row and column or more), where the minimum degree on
``A + A^T`` takes time quadratic in a dense row's length: the complex ``M`` of the Brusselator grid's Hopf
system (one dense row and column) is factored in 54 ms with ``MMD_AT_PLUS_A`` and in 4.3 ms with COLAMD at
10^4 unknowns (2.5 and 0.7 ms at 2000), with the same fill. (The engine's own Jacobians keep their
ordering: their bordered matrices are eliminated with an LU of ``F_x`` alone.)"""

BORDERED_PIVOTING = 0.1
"""SuperLU's threshold for keeping the diagonal pivot (``diag_pivot_thresh``) in bordered matrices whose
``A`` is nearly singular (the Jordan-chain systems at an EP): partial pivoting (1.0) takes the dense border
row as the pivot wherever it is the larger entry, and the rows it is eliminated from fill in completely. At
an EP of a 20,000-DOF rotor, ``[[L, s w], [s u^H, 0]]`` took 3 s and 3.5e7 entries with partial pivoting,
0.1 s and 3.0e5 with threshold 0.1 (the usual threshold of sparse LU codes), the solutions agreeing to
1e-8."""


def bordered(Fx, Fp: np.ndarray, row: np.ndarray):
    """The square matrix ``[[Fx, Fp], [row]]`` (sparse when ``Fx`` is sparse; ``Fx`` may be a
    :class:`StructuredJacobian`, whose entries are assembled)."""
    if isinstance(Fx, StructuredJacobian):
        Fx = Fx.matrix()
    if sp.issparse(Fx):
        return sp.bmat([[Fx, Fp[:, None]], [row[None, :-1], row[-1:, None]]], format="csc")
    out = np.empty((Fx.shape[0] + 1, Fx.shape[1] + 1), dtype=np.result_type(Fx, Fp, row))
    out[:-1, :-1], out[:-1, -1], out[-1] = Fx, Fp, row
    return out


def bordered_singular(A, b: np.ndarray, c: np.ndarray):
    """``[[A, b], [c^H, 0]]``: a (nearly) singular ``A`` bordered by vectors not orthogonal to its left and right
    null vectors, which makes it nonsingular (sparse CSC when ``A`` is sparse)."""
    return bordered(A, b, np.r_[c.conj(), 0.0])


def real_form(A):
    """``[[Re A, -Im A], [Im A, Re A]]``: the complex ``A`` as a real matrix acting on ``(Re z, Im z)``
    (sparse CSC when ``A`` is sparse)."""
    if sp.issparse(A):
        return sp.bmat([[A.real, -A.imag], [A.imag, A.real]], format="csc")
    return np.block([[A.real, -A.imag], [A.imag, A.real]])


def companion_pencil(mats, sparse: bool = False):
    """First companion linearisation ``A z = lam B z`` of ``sum_j lam^j mats[j]``,
    ``z = (u, lam u, ..., lam^(d-1) u)`` (CSR matrices with ``sparse``, else dense arrays)."""
    d, n = len(mats) - 1, mats[0].shape[0]
    to = (lambda M: sp.csr_matrix(M)) if sparse else (lambda M: M.toarray() if sp.issparse(M) else np.asarray(M))
    I = sp.identity(n, format="csr") if sparse else np.eye(n)
    Z: Any = None if sparse else np.zeros((n, n))  # (an empty block of sp.bmat, zeros of np.block)
    A_blocks: list[list[Any]] = [[(I if j == i + 1 else Z) for j in range(d)] for i in range(d - 1)]
    A_blocks.append([-to(mats[j]) for j in range(d)])
    B_blocks: list[list[Any]] = [
        [(I if (i == j and i < d - 1) else (to(mats[d]) if i == j else Z)) for j in range(d)] for i in range(d)
    ]
    if sparse:
        return sp.bmat(A_blocks, format="csr"), sp.bmat(B_blocks, format="csr")
    return np.block(A_blocks), np.block(B_blocks)


def companion_shift_invert(mats, sigma: complex) -> spla.LinearOperator:
    """``(A - sigma B)^-1 B`` of the first companion pencil of :func:`companion_pencil` (``d n x d n``) with one
    sparse LU of the ``n x n`` ``L(sigma)`` (its eigenvalues are ``1 / (lam - sigma)``): the block rows above
    the last give ``z_i = sigma^i z_0 + c_i``, and the last ``L(sigma) z_0 = -(b_last + sum_j A_j c_j + sigma
    A_d c_(d-1))``. Real (real arithmetic, a real LU: several times cheaper) for real coefficients and a real
    ``sigma``, complex otherwise. Raises scipy's RuntimeError where ``L(sigma)`` is exactly singular."""
    d, n = len(mats) - 1, mats[0].shape[0]
    real = np.isreal(sigma) and not any(np.iscomplexobj(A.data if sp.issparse(A) else A) for A in mats)
    dtype, sigma = (float, float(np.real(sigma))) if real else (complex, complex(sigma))
    mats = [sp.csc_matrix(A, dtype=dtype) for A in mats]
    lu = spla.splu(sum(sigma**j * A for j, A in enumerate(mats)).tocsc())

    def apply(w: np.ndarray) -> np.ndarray:
        w = w.reshape(d, n)
        b = [*w[:-1], mats[d] @ w[-1]]  # B w
        c = [np.zeros(n, dtype)]
        for i in range(d - 1):
            c.append(sigma * c[-1] + b[i])
        rhs = b[-1] + sum(mats[j] @ c[j] for j in range(1, d)) + sigma * (mats[d] @ c[-1])
        z0 = -lu.solve(rhs)
        return np.concatenate([sigma**i * z0 + c[i] for i in range(d)])

    return spla.LinearOperator((d * n, d * n), matvec=apply, dtype=dtype)


def companion_matrix(lower: np.ndarray) -> np.ndarray:
    """The companion matrices ``(..., d n, d n)`` of monic matrix polynomials from their last block rows
    ``lower = -A_d^{-1} [A_0 ... A_{d-1}]``, ``(..., n, d n)`` (identities on the block superdiagonal above)."""
    n, dn = lower.shape[-2:]
    A = np.zeros((*lower.shape[:-2], dn, dn), dtype=lower.dtype)
    A[..., : dn - n, n:] = np.eye(dn - n)
    A[..., dn - n :, :] = lower
    return A


def _permutation_parity(perm: np.ndarray) -> int:
    """+1 for an even permutation, -1 for an odd one."""
    n = perm.size
    graph = sp.csr_matrix((np.ones(n), (np.arange(n), perm)), shape=(n, n))
    cycles = csgraph.connected_components(graph, directed=True, connection="weak")[0]
    return -1 if (n - cycles) % 2 else 1


class Factorization:
    """LU factorisation of a square dense or sparse matrix; ``ordering`` is SuperLU's column ordering for a
    sparse one (:data:`BORDERED_ORDERING` for a matrix with dense rows or columns) and ``pivoting`` its
    threshold for a diagonal pivot (1.0: partial pivoting; :data:`BORDERED_PIVOTING` for a bordered matrix
    of a nearly singular one).

    ``singular`` is True when a pivot vanished exactly; ``sign`` and ``logabsdet`` give the
    determinant as ``sign * exp(logabsdet)`` without overflow. The class attribute ``made`` counts
    the factorisations made in this process (every LU of the package goes through this class), so a
    caller can count those of a run as a difference.
    """

    made = 0

    def __init__(self, A, ordering: str = "MMD_AT_PLUS_A", pivoting: float = 1.0) -> None:
        Factorization.made += 1
        self.sparse = sp.issparse(A)
        self.shape = A.shape
        if self.sparse:
            try:
                self._lu = spla.splu(sp.csc_matrix(A), permc_spec=ordering, diag_pivot_thresh=pivoting)
            except RuntimeError:  # "Factor is exactly singular"
                self._lu, self.singular = None, True
                self.sign: float | complex = 0.0
                self.logabsdet = -np.inf
                return
            diag = self._lu.U.diagonal()
            parity = _permutation_parity(self._lu.perm_r) * _permutation_parity(self._lu.perm_c)
        else:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", sla.LinAlgWarning)
                self._lu = sla.lu_factor(A, check_finite=False)
            diag = np.diag(self._lu[0])
            swaps = np.count_nonzero(self._lu[1] != np.arange(len(self._lu[1])))
            parity = -1 if swaps % 2 else 1
        self.singular = bool(np.any(diag == 0) or not np.all(np.isfinite(diag)))
        with np.errstate(divide="ignore"):
            self.logabsdet = float(np.sum(np.log(np.abs(diag))))
        sign = parity * np.prod(np.sign(diag))  # a phase for complex matrices
        self.sign = 0.0 if self.singular else (complex(sign) if np.iscomplexobj(sign) else float(sign))

    def solve(self, b: np.ndarray, transpose: bool = False) -> np.ndarray:
        """Solve ``A y = b`` (or ``A^T y = b``); non-finite entries signal a singular matrix."""
        if self._lu is None:
            return np.full(b.shape, np.nan)
        if self.sparse:
            trans = "T" if transpose else "N"
            if np.iscomplexobj(b) and not np.iscomplexobj(self._lu.U.data):  # (a real LU, a complex b)
                return self._lu.solve(np.ascontiguousarray(b.real), trans=trans) + 1j * self._lu.solve(
                    np.ascontiguousarray(b.imag), trans=trans
                )
            return self._lu.solve(b, trans=trans)
        with np.errstate(all="ignore"):
            return sla.lu_solve(self._lu, b, trans=1 if transpose else 0, check_finite=False)

    def rcond(self, A) -> float:
        """Estimate of the reciprocal 1-norm condition number of ``A`` (this matrix)."""
        if self.singular:
            return 0.0
        n = self.shape[0]
        inverse = spla.LinearOperator(
            self.shape, matvec=self.solve, rmatvec=lambda y: self.solve(y, transpose=True), dtype=float
        )
        norm_a = spla.norm(A, 1) if self.sparse else np.linalg.norm(A, 1)
        norm_inv = (
            spla.onenormest(inverse)
            if n > 4
            else np.linalg.norm(np.column_stack([self.solve(e) for e in np.eye(n)]), 1)
        )
        return float(1.0 / (norm_a * norm_inv)) if norm_a * norm_inv > 0 else 0.0


class BorderedFactorization:
    """Solves with ``B = [[A, b], [c^T, d]]`` through a sparse LU of ``A`` alone (block elimination).

    ``det B = det A * (d - c^T A^{-1} b)``. Every solve is checked against ``B`` and refined
    up to twice; should that not reach full accuracy (``A`` nearly singular, as at a fold),
    the solve falls back to an LU of the assembled ``B``, built once when first needed.
    """

    def __init__(self, A, b: np.ndarray, row: np.ndarray, lu: Factorization) -> None:
        self.A, self.b, self.row, self.c, self.d, self.lu = A, b, row, row[:-1], row[-1], lu
        self.v = lu.solve(b)
        self.schur = float(self.d - self.c @ self.v)
        self.singular = self.schur == 0 or not np.isfinite(self.schur)
        self.sign = 0.0 if self.singular else lu.sign * float(np.sign(self.schur))
        with np.errstate(divide="ignore"):
            self.logabsdet = lu.logabsdet + float(np.log(abs(self.schur)))
        self._full: Factorization | None = None

    def _eliminate(self, r: np.ndarray) -> np.ndarray:
        w = self.lu.solve(r[:-1])
        y = (r[-1] - self.c @ w) / self.schur
        return np.r_[w - y * self.v, y]

    def _apply(self, z: np.ndarray) -> np.ndarray:
        return np.r_[self.A @ z[:-1] + self.b * z[-1], self.c @ z[:-1] + self.d * z[-1]]

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve ``B z = rhs``."""
        scale = np.max(np.abs(rhs)) + 1e-300
        with np.errstate(all="ignore"):
            z = self._eliminate(rhs)
            for _ in range(2):
                r = rhs - self._apply(z)
                if np.max(np.abs(r)) <= 1e-13 * scale:
                    return z
                z = z + self._eliminate(r)
            if np.max(np.abs(rhs - self._apply(z))) <= 1e-11 * scale:
                return z
        if self._full is None:
            self._full = Factorization(bordered(self.A, self.b, self.row))
        return self._full.solve(rhs)


def factor_bordered(Fx, Fp: np.ndarray, row: np.ndarray):
    """Factorisation of ``[[Fx, Fp], [row]]``: block elimination for sparse ``Fx``, else a full LU."""
    if sp.issparse(Fx):
        lu = Factorization(Fx)
        if not lu.singular:
            factor = BorderedFactorization(Fx, Fp, row, lu)
            if not factor.singular:
                return factor
    return Factorization(bordered(Fx, Fp, row))


class StructuredJacobian:
    """An ``F_x`` that solves the engine's bordered matrices ``[[F_x, F_p], [row]]`` itself: the hook for a
    system whose Jacobian comes with a factorisation already made.

    The minimally augmented systems of :mod:`pathfollow.codim2` factor their bordered matrix ``M`` to
    evaluate the residual; the engine's Jacobian differs from ``M`` by a few rows and columns, so its
    solves follow from that LU (:class:`LowRankUpdate`) and factoring it again would double the work. A
    ``jac`` returns such an object in place of ``F_x``: :meth:`Corrector.factor
    <pathfollow.corrector.Corrector.factor>` then calls :meth:`factor`, and the Newton step makes no chord
    step (the new Jacobian costs no factorisation). Whatever needs the entries (eigenvalues, branch switching,
    :func:`bordered`) takes :meth:`matrix`; the start's singularity test takes :meth:`factor_full`. The
    solvers :meth:`factor` returns have ``solve(rhs)``, ``sign``, ``logabsdet`` (``nan`` when unknown),
    ``singular`` and ``chord = False``. The eigenpair systems of sparse families return one too
    (:class:`~pathfollow.eigenjacobian.EigenJacobian`): there the assembled matrix's dense rows and columns
    would fill its LU.
    """

    shape: tuple[int, int]

    def matrix(self):
        """The assembled ``F_x`` (sparse or dense)."""
        raise NotImplementedError

    def norm_inf(self) -> float:
        """``||F_x||_inf`` (for the corrector's rounding floor)."""
        raise NotImplementedError

    def finite(self) -> bool:
        """Whether every entry is finite."""
        raise NotImplementedError

    def factor(self, Fp: np.ndarray, row: np.ndarray):
        """A solver of ``[[F_x, Fp], [row]]``."""
        raise NotImplementedError

    def factor_full(self, Fp: np.ndarray, row: np.ndarray):
        """A solver of ``[[F_x, Fp], [row]]`` with ``rcond(A)`` as well (for the start's singularity test): an
        LU of the assembled matrix, unless the solver of :meth:`factor` has one."""
        return Factorization(bordered(self, Fp, row), BORDERED_ORDERING)


def _backward_error(K_apply, norm_K: float, z: np.ndarray, rhs: np.ndarray) -> float:
    """``|rhs - K z|_inf / (|K|_inf |z|_inf + |rhs|_inf)``: the relative backward error of a solution ``z``
    (about ``eps`` for a solve by a stable LU, whatever the conditioning)."""
    scale = norm_K * np.max(np.abs(z), initial=0.0) + np.max(np.abs(rhs), initial=0.0)
    if not np.all(np.isfinite(z)):
        return np.inf
    return float(np.max(np.abs(rhs - K_apply(z)), initial=0.0) / scale) if scale > 0 else 0.0


class LowRankUpdate:
    """Solves with ``K`` through the Woodbury formula for ``P = B + W Z^T``, equal or close to ``K``, for ``W``,
    ``Z`` of a few columns and a ``B`` cheap to solve with.

    ``P^{-1} r = y - Y S^{-1} Z^T y`` with ``y = B^{-1} r``, ``Y = B^{-1} W`` and the small dense
    ``S = I + Z^T Y``; ``det P = det B det S`` (``sign``, ``logabsdet``). Each solve is checked against ``K``
    (``K_apply``, with ``norm_K = ||K||_inf``) and refined up to three times; should its backward error stay
    above ``1e-11`` (``S`` ill-conditioned: ``K`` nearly singular), it falls back to an LU of the assembled
    ``K`` (``assemble()``), made once when first needed and counted in ``n_lu`` (and in ``counter.n_lu``);
    without ``assemble`` the solve is NaN (a singular ``K``). ``P = K`` for the minimally augmented systems;
    ``approximate`` is for a ``P`` only close to ``K`` (the eigenpair systems, whose ``B`` is shifted off the
    eigenvalue): GMRES preconditioned with ``P`` then comes before the fallback, and ``det P`` has the sign
    of ``det K`` unless ``K`` is within that distance of a singular matrix. Transposed solves (and
    :meth:`rcond`) take ``B_solve(r, transpose=True)`` and ``K_apply(z, transpose=True)``: ``transposable``.
    ``Y``, when given, is ``B^{-1} W`` computed by the caller (more cheaply than column by column).
    """

    chord = False  # (a new Jacobian costs no factorisation: Newton reuses none)

    def __init__(
        self,
        B_solve,
        B_sign,
        B_logabsdet: float,
        W: np.ndarray,
        Z: np.ndarray,
        K_apply,
        norm_K: float,
        assemble=None,
        counter: KeptFactorization | None = None,
        transposable: bool = False,
        approximate: bool = False,
        Y: np.ndarray | None = None,
    ) -> None:
        self.B_solve, self.K_apply, self.norm_K, self.assemble = B_solve, K_apply, norm_K, assemble
        self.counter, self.transposable, self.approximate = counter, transposable, approximate
        self.W, self.Z = W, Z
        self.Y = B_solve(W) if Y is None else Y
        self._Y_T: np.ndarray | None = None
        S = np.eye(W.shape[1]) + Z.T @ self.Y
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", sla.LinAlgWarning)
            self._S = sla.lu_factor(S, check_finite=False) if np.all(np.isfinite(S)) else None
        diag = np.diag(self._S[0]) if self._S is not None else np.zeros(1)
        self.singular = bool(B_sign == 0 or np.any(diag == 0) or not np.all(np.isfinite(diag)))
        swaps = np.count_nonzero(self._S[1] != np.arange(len(self._S[1]))) if self._S is not None else 0
        sign = B_sign * (-1 if swaps % 2 else 1) * np.prod(np.sign(diag))
        self.sign = 0.0 if self.singular else (complex(sign) if np.iscomplexobj(sign) else float(sign))
        with np.errstate(divide="ignore"):
            self.logabsdet = float(B_logabsdet + np.sum(np.log(np.abs(diag))))
        self.n_lu = 0
        self._full: Factorization | None = None
        self.exact = True  # (every solve so far refined to a backward error of 1e-14)

    def _woodbury(self, r: np.ndarray, transpose: bool = False) -> np.ndarray:
        if not transpose:
            y = self.B_solve(r)
            return y - self.Y @ sla.lu_solve(self._S, self.Z.T @ y, check_finite=False)
        if self._Y_T is None:  # (P^T = B^T + Z W^T, whose small matrix is S^T)
            self._Y_T = self.B_solve(self.Z, transpose=True)
        y = self.B_solve(r, transpose=True)
        return y - self._Y_T @ sla.lu_solve(self._S, self.W.T @ y, trans=1, check_finite=False)

    def solve(self, rhs: np.ndarray, transpose: bool = False) -> np.ndarray:
        """Solve ``K z = rhs`` (``K^T z = rhs`` with ``transpose``, for a ``transposable`` one)."""
        if transpose and not self.transposable:
            raise ValueError("this LowRankUpdate was given no transposed solves")
        K_apply = (lambda z: self.K_apply(z, transpose=True)) if transpose else self.K_apply
        if self._full is None and self._S is not None:
            with np.errstate(all="ignore"):
                z = self._woodbury(rhs, transpose)
                for _ in range(3):
                    error = _backward_error(K_apply, self.norm_K, z, rhs)
                    if error <= 1e-14 or not np.isfinite(error):
                        break
                    z = z + self._woodbury(rhs - K_apply(z), transpose)
                error = _backward_error(K_apply, self.norm_K, z, rhs)
                if error <= 1e-11:
                    self.exact &= error <= 1e-14
                    return z
                self.exact = False
                if self.approximate:
                    z = _gmres(K_apply, lambda r: self._woodbury(r, transpose), rhs, self.norm_K, 30)[0]
                    if z is not None:
                        return z
        if self.assemble is None:
            return np.full(rhs.shape, np.nan)
        if self._full is None:
            self._full = Factorization(self.assemble(), BORDERED_ORDERING)
            self.n_lu += 1
            if self.counter is not None:
                self.counter.n_lu += 1
        return self._full.solve(rhs, transpose=transpose)

    def rcond(self, A) -> float:
        """Estimate of the reciprocal 1-norm condition number of ``K`` (``A``, assembled), from solves alone
        (a ``transposable`` one). 0 when a solve failed or was not refined to a backward error of 1e-14: the
        solves of a (nearly) singular ``K`` by GMRES stop at 1e-12, which would put the estimate there."""
        N = self.Y.shape[0]
        inverse = spla.LinearOperator(
            (N, N), matvec=lambda z: self.solve(z.ravel()), rmatvec=lambda y: self.solve(y.ravel(), True), dtype=float
        )
        self.exact = True
        try:
            with np.errstate(all="ignore"):
                norm_inv = float(spla.onenormest(inverse))
        except np.linalg.LinAlgError:
            return 0.0
        norm_a = float(spla.norm(A, 1)) if sp.issparse(A) else float(np.linalg.norm(A, 1))
        ok = self.exact and np.isfinite(norm_inv) and norm_a * norm_inv > 0
        return 1.0 / (norm_a * norm_inv) if ok else 0.0


class KeptFactorization:
    """The LU of one matrix kept between the solves of nearby ones (a preconditioner for :class:`KrylovSolve`),
    with the count of the factorisations made for it or for a fallback (``n_lu``) and of GMRES iterations
    (``iterations``)."""

    def __init__(self) -> None:
        self.lu: Factorization | None = None
        self.n_lu = 0
        self.iterations = 0

    def refactor(self, K) -> Factorization:
        self.lu = Factorization(K, BORDERED_ORDERING)
        self.n_lu += 1
        return self.lu


class KrylovSolve:
    """Solves with ``K`` by GMRES preconditioned with the LU of a nearby matrix kept in ``kept``.

    For a matrix that changes a little from solve to solve (the Jacobian along a curve), an LU made at an
    earlier point makes ``K P^{-1}`` close to the identity: right-preconditioned GMRES (so that the residual
    it minimises is the true one) converges in a few iterations of one solve and one product each, to a
    backward error of ``1e-13``. ``K`` is factored (once, counted in ``kept.n_lu``) and its LU kept instead
    when none is kept, when GMRES needs more than ``refresh`` iterations (the kept LU has gone stale: the
    next solves start from the new one) or when it does not converge in ``max_iter``. ``sign`` and
    ``logabsdet`` are those of ``K`` when it was factored, else ``nan``: a preconditioned solve gives no
    determinant.
    """

    chord = False  # (Newton reuses no factorisation: the kept one serves every iteration)

    def __init__(
        self, K_apply, norm_K: float, assemble, kept: KeptFactorization, refresh: int = 12, max_iter: int = 30
    ) -> None:
        self.K_apply, self.norm_K, self.assemble, self.kept = K_apply, norm_K, assemble, kept
        self.refresh, self.max_iter = refresh, max_iter
        self._own: Factorization | None = None
        self.singular = False
        self.sign: float | complex = np.nan
        self.logabsdet = np.nan

    def _factor(self) -> Factorization:
        self._own = self.kept.refactor(self.assemble())
        self.singular = self._own.singular
        self.sign, self.logabsdet = self._own.sign, self._own.logabsdet
        return self._own

    def solve(self, rhs: np.ndarray) -> np.ndarray:
        """Solve ``K z = rhs``."""
        if self._own is not None:
            return self._refined(self._own, rhs)
        if self.kept.lu is None or self.kept.lu.singular:
            return self._refined(self._factor(), rhs)
        with np.errstate(all="ignore"):
            z, iterations = _gmres(self.K_apply, self.kept.lu.solve, rhs, self.norm_K, self.max_iter)
        self.kept.iterations += iterations
        if z is None:
            return self._refined(self._factor(), rhs)
        if iterations > self.refresh:
            self._factor()
        return z

    def _refined(self, lu: Factorization, rhs: np.ndarray) -> np.ndarray:
        with np.errstate(all="ignore"):
            z = lu.solve(rhs)
            if _backward_error(self.K_apply, self.norm_K, z, rhs) > 1e-14:
                z = z + lu.solve(rhs - self.K_apply(z))
        return z


def _gmres(K_apply, P_solve, b: np.ndarray, norm_K: float, max_iter: int, tol: float = 1e-13):
    """Right-preconditioned GMRES for ``K z = b`` from ``z = 0``: ``(z, iterations)``, ``z`` None without
    convergence to the backward error ``tol`` in ``max_iter`` iterations. Arnoldi by modified Gram-Schmidt,
    done twice (the basis stays orthogonal to rounding); the small least-squares problem solved afresh at
    each iteration (it has at most ``max_iter`` columns)."""
    beta = float(np.linalg.norm(b))
    if beta == 0:
        return np.zeros_like(b), 0
    V = np.zeros((max_iter + 1, b.size), dtype=b.dtype)
    Zs = np.zeros((max_iter, b.size), dtype=b.dtype)
    H = np.zeros((max_iter + 1, max_iter), dtype=b.dtype)
    V[0] = b / beta
    target = None
    for j in range(max_iter):
        Zs[j] = P_solve(V[j])
        if target is None:  # the backward-error target, with |z| estimated by the first preconditioned vector
            target = tol * (norm_K * beta * np.max(np.abs(Zs[0])) + np.max(np.abs(b)))  # (|r|_inf <= |r|_2)
        w = K_apply(Zs[j])
        if not (np.all(np.isfinite(Zs[j])) and np.all(np.isfinite(w))):
            return None, j + 1  # (a singular preconditioner)
        for _ in range(2):
            h = V[: j + 1].conj() @ w
            w = w - h @ V[: j + 1]
            H[: j + 1, j] += h
        H[j + 1, j] = np.linalg.norm(w)
        e1 = np.zeros(j + 2, dtype=b.dtype)
        e1[0] = beta
        y = np.linalg.lstsq(H[: j + 2, : j + 1], e1, rcond=None)[0]
        z = y @ Zs[: j + 1]
        converged = np.linalg.norm(H[: j + 2, : j + 1] @ y - e1) <= target or H[j + 1, j] == 0
        if converged:
            if _backward_error(K_apply, norm_K, z, b) <= 1e-12:
                return z, j + 1
            return None, j + 1
        V[j + 1] = w / H[j + 1, j]
    return None, max_iter


def least_squares(J, b: np.ndarray) -> np.ndarray:
    """The least-squares solution of the overdetermined ``J y = b`` (full column rank): LAPACK's ``gelsy``
    (QR with column pivoting, a third of the SVD-based ``gelsd``'s time at 30 unknowns) when dense; when
    sparse, the augmented system ``[[I, J], [J^T, 0]] (r, y) = (b, 0)``, whose LU keeps the conditioning of
    ``J`` (normal equations would square it)."""
    if not sp.issparse(J):
        return sla.lstsq(J, b, check_finite=False, lapack_driver="gelsy")[0]
    m, k = J.shape
    augmented = sp.bmat([[sp.identity(m, format="csc"), J], [J.T, None]], format="csc")
    return Factorization(augmented).solve(np.r_[b, np.zeros(k)])[m:]


def real_direction(z: np.ndarray) -> np.ndarray:
    """The real unit vector closest to ``z`` up to a phase."""
    k = int(np.argmax(np.abs(z)))
    z = (z * np.exp(-1j * np.angle(z[k]))).real
    return z / np.linalg.norm(z)


def null_vector(A, transpose: bool = False, iterations: int = 3) -> np.ndarray:
    """Unit vector spanning the (numerical) null space of a square, nearly singular matrix.

    Dense matrices use the SVD; sparse ones inverse iteration on a sparse LU, shifted by a
    tiny multiple of the identity when the matrix is exactly singular.
    """
    if not sp.issparse(A):
        u, _, vt = np.linalg.svd(A)
        return u[:, -1] if transpose else vt[-1]
    n = A.shape[0]
    lu = Factorization(A)
    if lu.singular:
        lu = Factorization(A + 1e-13 * spla.norm(A, 1) * sp.identity(n, format="csc"))
    v = np.cos(np.arange(1, n + 1))  # deterministic start, not orthogonal to any sparse pattern
    for _ in range(iterations):
        v = lu.solve(v / np.linalg.norm(v), transpose=transpose)
    return v / np.linalg.norm(v)


def null_space(A, k: int, transpose: bool = False, iterations: int = 4) -> np.ndarray:
    """Orthonormal basis ``(n, k)`` of the ``k``-dimensional numerical null space of ``A``
    (of ``A^H`` with ``transpose``): the SVD when dense, block inverse iteration on a sparse LU otherwise."""
    return _null_spaces(A, k, iterations, (not transpose, transpose))[1 if transpose else 0]


def null_spaces(A, k: int, iterations: int = 4) -> tuple[np.ndarray, np.ndarray]:
    """The bases of :func:`null_space` of ``A`` and of ``A^H`` from one SVD or one sparse LU."""
    V, W = _null_spaces(A, k, iterations, (True, True))
    assert V is not None and W is not None
    return V, W


def _null_spaces(A, k: int, iterations: int, sides: tuple[bool, bool]):
    if not sp.issparse(A):
        u, _, vh = np.linalg.svd(A)
        return vh[-k:].conj().T, u[:, -k:]
    n = A.shape[0]
    A = sp.csc_matrix(A)
    lu = Factorization(A)
    if lu.singular:
        lu = Factorization(A + 1e-13 * spla.norm(A, 1) * sp.identity(n, format="csc"))
    start = np.cos(np.outer(np.arange(1, n + 1), np.arange(1, k + 1)) * 0.7).astype(A.dtype)
    V, W = (start if side else None for side in sides)
    for _ in range(iterations):  # (A^H y = x is y = conj(A^-T conj(x)))
        V = None if V is None else np.linalg.qr(lu.solve(V))[0]
        W = None if W is None else np.linalg.qr(lu.solve(W.conj(), transpose=True).conj())[0]
    return V, W
