"""Bordered factorisations against numpy's dense solve and slogdet, and against scipy's sparse solve."""

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla
from hypothesis import given, settings
from hypothesis import strategies as st

from pathfollow.linalg import (
    Factorization,
    KeptFactorization,
    KrylovSolve,
    LowRankUpdate,
    bordered,
    companion_pencil,
    companion_shift_invert,
    factor_bordered,
    null_vector,
)


@settings(max_examples=40, deadline=None)
@given(st.integers(2, 30), st.integers(0, 2**32 - 1), st.booleans())
def test_determinant_sign_and_solve(n, seed, sparse):
    rng = np.random.default_rng(seed)
    A = sp.random(n, n, density=0.3, random_state=rng) + sp.diags(rng.uniform(-3, 3, n))
    b, row = rng.standard_normal(n), rng.standard_normal(n + 1)
    Fx = A.tocsc() if sparse else A.toarray()
    B = bordered(Fx, b, row)
    dense = B.toarray() if sparse else B
    sign, logdet = np.linalg.slogdet(dense)
    if abs(logdet) > 1e3 or np.linalg.cond(dense) > 1e8:
        return
    rhs = rng.standard_normal(n + 1)
    for lu in (factor_bordered(Fx, b, row), Factorization(B)):
        assert lu.sign == sign
        assert abs(lu.logabsdet - logdet) <= 1e-8 * (1 + abs(logdet))
        assert np.allclose(lu.solve(rhs), np.linalg.solve(dense, rhs), rtol=1e-7, atol=1e-9)


def test_null_vector_of_a_singular_matrix():
    rng = np.random.default_rng(1)
    u = rng.standard_normal(6)
    M = rng.standard_normal((6, 6))
    M -= np.outer(M @ u, u) / (u @ u)  # M u = 0
    for matrix in (M, sp.csc_matrix(M)):
        v = null_vector(matrix)
        assert abs(abs(v @ u) / np.linalg.norm(u) - 1) < 1e-8


@settings(max_examples=25, deadline=None)
@given(st.integers(3, 40), st.integers(0, 2**32 - 1), st.booleans())
def test_low_rank_update_solves_and_determinant(n, seed, sparse):
    """K = B + W Z^T solved through B's LU (Woodbury): against numpy's solve and slogdet."""
    rng = np.random.default_rng(seed)
    B = sp.random(n, n, density=0.3, random_state=rng) + sp.diags(rng.uniform(1, 3, n) * rng.choice([-1, 1], n))
    B = B.tocsc() if sparse else B.toarray()
    W, Z = rng.standard_normal((n, 3)), rng.standard_normal((n, 3))
    K = (B.toarray() if sparse else B) + W @ Z.T
    sign, logdet = np.linalg.slogdet(K)
    if np.linalg.cond(K) > 1e8 or np.linalg.cond(B.toarray() if sparse else B) > 1e8:
        return
    lu = Factorization(B)
    solver = LowRankUpdate(
        lu.solve, lu.sign, lu.logabsdet, W, Z, lambda z: K @ z, float(np.abs(K).sum(axis=1).max()), lambda: K
    )
    rhs = rng.standard_normal(n)
    assert solver.sign == sign and abs(solver.logabsdet - logdet) <= 1e-8 * (1 + abs(logdet))
    assert np.allclose(solver.solve(rhs), np.linalg.solve(K, rhs), rtol=1e-9, atol=1e-11) and solver.n_lu == 0


def test_krylov_solve_with_a_kept_lu_of_a_nearby_matrix():
    """GMRES preconditioned with the LU of a nearby matrix: a few iterations, no new LU; a far one: refactored."""
    rng = np.random.default_rng(3)
    n = 300
    K0 = (
        sp.diags([np.ones(n - 1), -2.5 * np.ones(n), np.ones(n - 1)], [-1, 0, 1])
        + sp.random(n, n, density=0.01, random_state=rng)
    ).tocsc()
    kept = KeptFactorization()
    kept.refactor(K0)
    rhs = rng.standard_normal(n)
    K1 = (K0 + 1e-3 * sp.random(n, n, density=0.02, random_state=rng)).tocsc()
    norm = float(abs(K1).sum(axis=1).max())
    solver = KrylovSolve(lambda z: K1 @ z, norm, lambda: K1, kept)
    z = solver.solve(rhs)
    assert np.allclose(z, spla.spsolve(K1, rhs), rtol=1e-10, atol=1e-12)
    assert kept.n_lu == 1 and 0 < kept.iterations <= 6 and np.isnan(solver.sign)
    K2 = (K0 + sp.diags(rng.uniform(-2, 2, n))).tocsc()  # far: GMRES gives up, K2 is factored and kept
    z = KrylovSolve(lambda z: K2 @ z, float(abs(K2).sum(axis=1).max()), lambda: K2, kept, max_iter=5).solve(rhs)
    assert np.allclose(z, spla.spsolve(K2, rhs), rtol=1e-10, atol=1e-12) and kept.n_lu == 2


@settings(max_examples=20, deadline=None)
@given(n=st.integers(2, 12), degree=st.integers(1, 4), seed=st.integers(0, 2**16), real=st.booleans())
def test_companion_shift_invert_is_the_pencils(n, degree, seed, real):
    """The shift-inverted companion operator applied through one n x n LU equals ``(A - sigma B)^-1 B`` of the
    pencil (formed and solved densely), for any degree; in real arithmetic for a real family and a real shift."""
    rng = np.random.default_rng(seed)
    mats = [sp.random(n, n, 0.5, random_state=rng, format="csr") + sp.identity(n) for _ in range(degree + 1)]
    sigma = complex(rng.standard_normal(), 0.0 if real else rng.standard_normal())
    A, B = (X.toarray() for X in companion_pencil(mats, sparse=True))
    want = np.linalg.solve(A - sigma * B, B)
    op = companion_shift_invert(mats, sigma)
    assert op.dtype == (float if real else complex)
    got = np.column_stack([op.matvec(e) for e in np.eye(degree * n)])
    assert np.abs(got - want).max() <= 1e-9 * max(1.0, np.abs(want).max())


def _eigenpair_jacobians(n: int, seed: int, units: float = 1.0):
    """The eigenpair system's Jacobian at an exact eigenpair of a random damped gyroscopic family: the sparse
    family's structured one and the dense family's assembled one."""
    import pathfollow as pf
    from pathfollow.eigenbranch import EigenSystem

    rng = np.random.default_rng(seed)
    R = rng.standard_normal((n, n))
    M, K = np.eye(n) + 0.1 * (R @ R.T) / n, np.diag(rng.uniform(1, 10, n) ** 2)
    G = rng.standard_normal((n, n))
    C = 0.05 * np.eye(n) + (G - G.T)
    lam_all, V = sla.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))
    k = int(rng.integers(2 * n))
    lam, u = complex(lam_all[k]), V[:n, k] / np.linalg.norm(V[:n, k])
    M, C, K = (units * A for A in (M, C, K))
    out = []
    for mats in ((M, C, K), tuple(sp.csr_matrix(A) for A in (M, C, K))):
        m_, c_, k_ = mats
        family = pf.QuadraticFamily(m_, pf.Linear(0 * c_, {"s": c_}), pf.Linear(0 * k_, {"s": k_}))
        system = EigenSystem(family, "s", {}, u)
        out.append(system.jac(system.pack(u / np.vdot(u, u), lam), 1.0))
    return out, rng


@settings(max_examples=30, deadline=None)
@given(st.integers(3, 25), st.integers(0, 2**32 - 1))
def test_eigenpair_jacobian_of_a_sparse_family_solves_like_its_assembled_matrix(n, seed):
    """At an eigenvalue ``L`` is singular; the structured Jacobian solves from an LU of ``L`` shifted off it: its
    solves, transposed solves, determinant sign and rcond are those of the assembled bordered matrix (dense
    solve and slogdet), in any units of force."""
    from pathfollow.eigenjacobian import EigenJacobian

    ((Fx_dense, Fp), (J, Fp_sparse)), rng = _eigenpair_jacobians(n, seed)
    assert isinstance(J, EigenJacobian) and np.allclose(Fp, Fp_sparse)
    assert np.allclose(J.matrix().toarray(), Fx_dense, rtol=1e-12, atol=1e-12)
    assert np.isclose(J.norm_inf(), np.abs(Fx_dense).sum(axis=1).max())
    row = rng.standard_normal(2 * n + 3)
    B = bordered(Fx_dense, Fp, row)
    if np.linalg.cond(B) > 1e8:  # (another eigenvalue within rounding of this one)
        return
    solver = J.factor(Fp, row)
    rhs = rng.standard_normal(2 * n + 3)
    for transpose in (False, True):
        expected = np.linalg.solve(B.T if transpose else B, rhs)
        assert np.allclose(
            solver.solve(rhs, transpose=transpose), expected, rtol=1e-8, atol=1e-10 * np.abs(expected).max()
        )
    sign, logdet = np.linalg.slogdet(B)
    assert solver.sign == sign and abs(solver.logabsdet - logdet) <= 1e-5 * (1 + abs(logdet))
    true = 1 / np.linalg.cond(B, 1)
    assert true * (1 - 1e-8) <= solver.rcond(B) <= 10 * true
    ((_, Fp_u), (J_u, _)), _ = _eigenpair_jacobians(n, seed, units=1e6)
    expected = np.linalg.solve(B, rhs)
    in_units = J_u.factor(Fp_u, 1e6 * row).solve(1e6 * rhs)
    assert np.allclose(in_units, expected, rtol=1e-8, atol=1e-10 * np.abs(expected).max())
