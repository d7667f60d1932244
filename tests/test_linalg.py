"""Bordered factorisations against numpy's dense solve and slogdet."""

import numpy as np
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from pathfollow.linalg import Factorization, bordered, factor_bordered, null_vector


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
