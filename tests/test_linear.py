"""pf.Linear: coefficients linear in named parameters, from constant matrices (what FE models give)."""

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import pathfollow as pf
from pathfollow.families import Coefficient
from problems import fe_rotor as fr


def random_terms(seed: int, n: int, sparse: bool):
    rng = np.random.default_rng(seed)
    if sparse:
        return [sp.random(n, n, 0.2, random_state=rng, format="csr") for _ in range(3)]
    return [rng.standard_normal((n, n)) for _ in range(3)]


@settings(max_examples=25, deadline=None)
@given(
    seed=st.integers(0, 2**16),
    sparse=st.booleans(),
    values=st.lists(st.floats(-1e3, 1e3), min_size=2, max_size=2),
)
def test_value_and_derivatives_are_the_linear_combination(seed, sparse, values):
    A0, A1, A2 = random_terms(seed, 7, sparse)
    a, b = values
    coef = Coefficient(pf.Linear(A0, {"a": A1, "b": A2}), "A")
    want = A0 + a * A1 + b * A2
    got = coef.value({"a": a, "b": b})
    assert sp.issparse(got) == sparse
    dense = lambda A: A.toarray() if sp.issparse(A) else A
    scale = 1 + np.abs(dense(A0)).max() + 1e3 * (np.abs(dense(A1)).max() + np.abs(dense(A2)).max())
    assert np.abs(dense(got) - dense(want)).max() <= 1e-13 * scale
    # exact derivatives (the terms), against central differences of the values
    h = 1e-3
    for name, term in (("a", A1), ("b", A2)):
        up, down = ({"a": a, "b": b, name: v} for v in ({"a": a, "b": b}[name] + s for s in (h, -h)))
        diff = (dense(coef.value(up)) - dense(coef.value(down))) / (2 * h)
        assert np.array_equal(dense(coef.derivative(name, {"a": a, "b": b})), dense(term))
        assert np.abs(diff - dense(term)).max() <= 1e-8 * scale


def test_a_sparse_value_owns_its_pattern():
    """Evaluations one after another stay right when a caller modifies one in place (they share no arrays)."""
    A0, A1, _ = random_terms(3, 30, True)
    lin = pf.Linear(A0, {"a": A1})
    first = lin(a=0.0)  # (entries of A1 alone switched off: dropped)
    first.data[:] = 7.0
    first.eliminate_zeros()
    assert abs(lin(a=2.0) - (A0 + 2.0 * A1)).max() <= 1e-14 * (1 + abs(A0).max() + abs(A1).max())


def test_mixed_dense_and_sparse_terms_are_one_kind():
    """A sparse term among dense ones makes every value and derivative sparse (no np.matrix from mixed sums)."""
    A0, A1, _ = random_terms(5, 6, False)
    coef = Coefficient(pf.Linear(A0, {"a": sp.csr_matrix(A1), "b": A1}), "A")
    at = {"a": 2.0, "b": -1.0}
    assert sp.issparse(coef.value(at)) and all(sp.issparse(coef.derivative(k, at)) for k in at)
    assert np.abs(coef.value(at).toarray() - (A0 + A1)).max() <= 1e-14 * (1 + np.abs(A0).max() + np.abs(A1).max())


def test_fe_rotor_family_agrees_with_its_matrices_and_callables():
    """The FE rotor (built on Linear) against its assembled matrices, and its eigenvalues against a family of
    plain callables of the same matrices (dense eig of the companion matrices)."""
    rotor = fr.friswell_5_9_1()
    fam = rotor.family()
    values = {"Omega": 250.0, "asym": 0.8, "kc": 1e5, "damping": 0.5}
    K, C, M = fam.matrices(fam.resolve(values))
    K_ref = rotor.K + 0.8 * rotor.K_yy + 1e5 * rotor.K_cross + 250.0 * rotor.K_c
    C_ref = 0.5 * rotor.C + rotor.C_internal + 250.0 * rotor.G
    assert abs(K - K_ref).max() <= 1e-12 * abs(K_ref).max() and abs(C - C_ref).max() <= 1e-12 * abs(C_ref).max()
    plain = pf.QuadraticFamily(
        rotor.M,
        lambda Omega=0.0, damping=1.0: damping * rotor.C + rotor.C_internal + Omega * rotor.G,
        lambda Omega=0.0, asym=1.0, kc=0.0: rotor.K + asym * rotor.K_yy + kc * rotor.K_cross + Omega * rotor.K_c,
    )
    for name in values:
        for j in range(3):
            d_lin, d_plain = (f.coefficients[j].derivative(name, fam.resolve(values)) for f in (fam, plain))
            if d_lin is None:
                assert d_plain is None
                continue
            size = abs(d_plain).max() or 1.0
            assert abs(d_lin - d_plain).max() <= 1e-9 * size
    grid = np.linspace(0.0, 400.0, 5)
    one = pf.campbell(fam, "Omega", (0.0, 400.0), fixed={"asym": 0.8}, p_eval=grid, k=6, shift=300j)
    two = pf.campbell(plain, "Omega", (0.0, 400.0), fixed={"asym": 0.8}, p_eval=grid, k=6, shift=300j)
    assert one.success and two.success
    a = np.sort_complex(np.array([br.eigenvalue for br in one.branches]).ravel())
    b = np.sort_complex(np.array([br.eigenvalue for br in two.branches]).ravel())
    assert np.allclose(a, b, rtol=1e-9)


def test_a_dense_linear_is_traced():
    """A dense Linear is traced by CasADi (exact expansions; the Jordan Newton's traced Jacobian)."""
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    fam = pf.QuadraticFamily(np.eye(2), pf.Linear(np.zeros((2, 2)), {"Omega": 2 * J}), np.eye(2))
    terms = fam.expansion("Omega", {"Omega": 0.3})
    assert terms is not None and np.array_equal(terms[1][1], 2 * J)
    one = np.ones((1, 1))  # lam^2 + c lam + 1: its EP at c = 2, lam = -1
    ep = pf.locate_ep(pf.QuadraticFamily(one, pf.Linear(0 * one, {"c": one}), one), {"c": 1.9, "lambda": -0.9}, ("c",))
    assert ep.success and abs(ep.params["c"] - 2.0) <= 1e-12 and abs(ep.eigenvalue + 1.0) <= 1e-10


@pytest.mark.parametrize(
    "args, match",
    [
        ((np.eye(2), [np.eye(2)]), "terms must map"),
        ((np.eye(2), {"a": np.eye(3)}), "mismatched shapes"),
        ((np.eye(2), {"a": np.array([[np.nan, 0], [0, 1]])}), "NaN or inf"),
        ((np.eye(2), {"a": np.eye(2)}, {"b": 1.0}), "unknown parameter"),
        ((np.eye(2), {"1a": np.eye(2)}), "terms must map"),
        (("x", {"a": np.eye(2)}), "numeric"),
    ],
)
def test_bad_input_is_refused(args, match):
    with pytest.raises(pf.InvalidInputError, match=match):
        pf.Linear(*args)
