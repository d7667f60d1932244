"""Property tests on random gyroscopic families: unfolding order, EP location and the Jordan structure."""

import numpy as np
from hypothesis import example, given, settings
from hypothesis import strategies as st

import pathfollow as pf


def random_rotor(seed: int, n: int):
    rng = np.random.default_rng(seed)
    w = np.cumsum(rng.uniform(1.0, 2.0, n))
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    G = np.kron(np.diag(np.arange(1, n + 1)), J)
    P = np.diag(np.repeat(w**2, 2))
    sym = lambda A: (A + A.T) / 2
    K, D = sym(rng.normal(size=(2 * n, 2 * n))), sym(rng.normal(size=(2 * n, 2 * n)))
    N = rng.normal(size=(2 * n, 2 * n))
    N = N - N.T
    fam = pf.QuadraticFamily(
        np.eye(2 * n),
        lambda Omega=0.0, delta=0.0: 2 * Omega * G + delta * D,
        lambda Omega=0.0, kappa=0.0, nu=0.0: P + Omega**2 * (G @ G) + kappa * K + nu * N,
    )
    return fam, w


def exact_near(fam, values, lam0):
    K, C, M = fam.matrices(values)
    m = K.shape[0]
    z = np.linalg.eigvals(np.block([[np.zeros((m, m)), np.eye(m)], [-K, -C]]))
    return z[np.argsort(np.abs(z - lam0))[:2]]


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 3), st.integers(0, 2))
def test_unfolding_at_the_doublets_is_first_order(seed, n, s):
    fam, w = random_rotor(seed, n)
    s = s % n
    lam0 = 1j * w[s]
    uf = pf.unfold(fam, {"Omega": 0.0}, lam0)
    errors = []
    for t in (2e-4, 1e-4):
        values = {"Omega": 0.3 * t, "kappa": t, "delta": 0.7 * t, "nu": -0.4 * t}
        predicted, exact = uf.eigenvalues(values), exact_near(fam, values, lam0)
        errors.append(min(max(abs(predicted - exact)), max(abs(predicted - exact[::-1]))))
    assert errors[1] <= 0.3 * errors[0] + 1e-13  # halving the perturbation quarters the error


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 3), st.integers(0, 2))
@example(4685, 1, 0)  # quadratic to 1e-13 in 2 steps, then 7 more at the rounding floor before the fix
def test_predicted_eps_of_random_rotors_are_located_and_defective(seed, n, s):
    fam, w = random_rotor(seed, n)
    s = s % n
    lam0 = 1j * w[s]
    fixed = {"delta": 1e-3, "nu": 2e-3}
    predictions = pf.unfold(fam, {"Omega": 0.0}, lam0).exceptional_points(("Omega", "kappa"), fixed)
    assert len(predictions) == 2  # a doublet at rest has definite signature: always an EP pair
    for guess in predictions:
        ep = pf.locate_ep(fam, guess, ("Omega", "kappa"), fixed)
        assert ep.success and ep.iterations <= 8 and ep.residual <= 1e-10
        z = exact_near(fam, ep.params, ep.eigenvalue)
        assert np.max(np.abs(z - ep.eigenvalue)) <= 1e-6
        # the EP of a real family comes with its conjugate
        conj = pf.locate_ep(
            fam,
            {**{k: ep.params[k] for k in ("Omega", "kappa")}, "lambda": np.conj(ep.eigenvalue)},
            ("Omega", "kappa"),
            fixed,
        )
        assert conj.success and abs(conj.eigenvalue - np.conj(ep.eigenvalue)) <= 1e-10
