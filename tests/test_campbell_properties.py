"""Random gyroscopic families (hypothesis), p_eval semantics, file round trips and bad input."""

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

import pathfollow as pf


def _random_gyroscopic(seed: int, n: int, perturbed: bool):
    rng = np.random.default_rng(seed)
    Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
    K0 = Q @ np.diag(rng.uniform(1, 9, n)) @ Q.T
    S = rng.standard_normal((n, n))
    G = S - S.T
    M = np.eye(n) + 0.1 * (lambda A: A @ A.T)(rng.standard_normal((n, n)))
    D = (lambda A: A @ A.T)(rng.standard_normal((n, n))) if perturbed else np.zeros((n, n))
    return pf.QuadraticFamily(M, lambda Omega: Omega * G + 0.05 * D, lambda Omega: K0 + Omega**2 * np.eye(n))


@pytest.mark.parametrize("method", ["arclength", "track", "eig"])
@settings(max_examples=10, deadline=None, derandomize=True)
@given(st.integers(0, 2**31 - 1), st.integers(2, 4), st.booleans())
def test_random_gyroscopic_branches(method, seed, n, perturbed):
    fam = _random_gyroscopic(seed, n, perturbed)
    p_eval = np.linspace(0.0, 1.5, 31)
    cd = pf.campbell(fam, "Omega", (0.0, 1.5), p_eval=p_eval, method=method)
    assert len(cd.branches) == 2 * n
    for br in cd.branches:
        assert br.status == "completed" and np.array_equal(br.p, p_eval)
        for p, lam, u in zip(br.p, br.eigenvalue, br.eigenvector):
            L = fam.matrix(lam, {"Omega": p})
            assert np.linalg.norm(L @ u) <= 1e-9 * np.linalg.norm(L)
        if not perturbed:  # conservative gyroscopic: stable, imaginary, with a Krein sign
            assert np.max(np.abs(br.eigenvalue.real)) <= 1e-9
    # identity: at every speed the branches are all the eigenvalues, once each
    for k, p in enumerate(p_eval):
        K, C, M = fam.matrices({"Omega": p})
        reference = sla.eigvals(
            np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
        )
        ours = np.array([br.eigenvalue[k] for br in cd.branches])
        assert _matched_distance(ours, reference) <= 1e-8
        assert _matched_distance(ours, ours.conj()) <= 1e-8  # a real family: closed under conjugation


def _matched_distance(a, b):
    """Largest distance in the best one-to-one matching of two sets of eigenvalues."""
    distance = np.abs(a[:, None] - b[None, :])
    rows, cols = linear_sum_assignment(distance)
    return distance[rows, cols].max()


def test_p_eval_values_exactly_and_in_order():
    fam = _random_gyroscopic(3, 2, False)
    p_eval = [0.0, 0.3, 0.31, 1.0, 1.2]
    cd = pf.campbell(fam, "Omega", (0.0, 1.2), p_eval=p_eval)
    for br in cd.branches:
        assert br.p.tolist() == p_eval


@pytest.mark.parametrize("suffix", [".npz", ".csv"])
def test_campbell_round_trip(tmp_path, suffix):
    fam = _random_gyroscopic(5, 2, True)
    cd = pf.campbell(fam, "Omega", (0.0, 1.0))
    cd.save(tmp_path / f"cd{suffix}")
    back = pf.CampbellDiagram.load(tmp_path / f"cd{suffix}", family=fam)
    for a, b in zip(cd.branches, back.branches):
        assert np.array_equal(a.p, b.p) and np.array_equal(a.eigenvalue, b.eigenvalue)
        assert list(a.krein) == list(b.krein)
        if suffix == ".npz":
            assert np.array_equal(a.eigenvector, b.eigenvector)
    assert [c.p for c in back.stability_events] == [c.p for c in cd.stability_events]


def test_bad_input_is_named():
    with pytest.raises(pf.InvalidInputError, match="square"):
        pf.QuadraticFamily(np.eye(2), np.zeros((2, 3)), np.eye(2))
    with pytest.raises(pf.InvalidInputError, match="mismatched"):
        pf.QuadraticFamily(np.eye(2), np.zeros((3, 3)), np.eye(2))
    fam = pf.QuadraticFamily(
        np.eye(2), lambda Omega: Omega * np.array([[0, -1], [1, 0.0]]), lambda Omega, g: g * np.eye(2)
    )
    assert fam.params == ("Omega", "g")
    with pytest.raises(pf.InvalidInputError, match="'g' has no default"):
        pf.campbell(fam, "Omega", (0, 1))
    with pytest.raises(pf.InvalidInputError, match="unknown parameter"):
        pf.campbell(fam, "speed", (0, 1), fixed={"g": 1.0})
    with pytest.raises(pf.InvalidInputError, match="unknown parameter"):
        pf.campbell(fam, "Omega", (0, 1), fixed={"g": 1.0, "h": 2.0})
    with pytest.raises(pf.InvalidInputError, match="different"):
        pf.campbell(fam, "Omega", (1, 1), fixed={"g": 1.0})
    with pytest.raises(pf.InvalidInputError, match="NaN"):
        pf.QuadraticFamily(np.eye(2), np.zeros((2, 2)), lambda Omega: np.eye(2) * np.nan)

    def raises(Omega):
        raise RuntimeError("broken model")

    with pytest.raises(pf.InvalidInputError, match="broken model"):
        pf.QuadraticFamily(np.eye(2), np.zeros((2, 2)), raises)


@pytest.mark.parametrize("method", ["arclength", "track", "eig"])
def test_branch_failing_midway_keeps_its_points(method):
    def K(Omega):
        if Omega > 0.5:
            raise RuntimeError("model undefined beyond 0.5")
        return np.diag([1.0, 4.0])

    fam = pf.QuadraticFamily(np.eye(2), lambda Omega: Omega * np.array([[0, -1], [1, 0.0]]), K)
    p_eval = np.linspace(0.0, 1.0, 21)
    with pytest.warns(pf.PathfollowWarning, match="4 of 4 branches failed"):  # loudly
        cd = pf.campbell(fam, "Omega", (0.0, 1.0), p_eval=p_eval, method=method)
    assert cd.status == "failed" and not cd.success and "undefined beyond 0.5" in cd.message
    for br in cd.branches:
        assert br.status == "failed" and "undefined beyond 0.5" in br.message
        assert np.array_equal(br.p, p_eval[: len(br.p)]) and br.p[-1] >= 0.45  # the values up to the failure


def test_critical_speeds_of_the_unperturbed_rotor():
    from problems import rotor6

    cd = pf.campbell(rotor6.family(), "Omega", (0.0, 8.0))
    found = sorted({round(c.p, 9) for c in cd.critical_speeds(harmonics=(1,))})
    # i (alpha w_s + eps s Omega) = i Omega  =>  Omega = alpha w_s / (1 - eps s), for eps s != 1
    expected = sorted(
        {
            round(b.alpha * b.omega_s / (1 - b.epsilon * b.s), 9)
            for b in rotor6.unperturbed_branches()
            if b.epsilon * b.s != 1 and 0 <= b.alpha * b.omega_s / (1 - b.epsilon * b.s) <= 8
        }
    )
    assert found == expected


def test_polynomial_family_of_degree_three():
    # the first diagonal entry is (lam - i p)(lam - 2i)(lam + 1), expanded; the second a constant cubic
    a, b, c = (lambda p: 1j * p), 2j, -1.0
    fam = pf.PolynomialFamily(
        [
            lambda p: np.diag([-a(p) * b * c, -1.0]),
            lambda p: np.diag([a(p) * b + b * c + c * a(p), 1.0]),
            lambda p: np.diag([-(a(p) + b + c), 1.0]),
            np.eye(2),
        ]
    )
    cd = pf.campbell(fam, "p", (0.5, 1.5), p_eval=np.linspace(0.5, 1.5, 11))
    assert len(cd.branches) == 6 and all(br.status == "completed" for br in cd.branches)
    moving = [br for br in cd.branches if np.ptp(br.eigenvalue.imag) > 0.5]
    assert len(moving) == 1 and np.allclose(moving[0].eigenvalue, 1j * moving[0].p, atol=1e-10)


def test_plot_and_dataframe():
    fam = _random_gyroscopic(7, 2, True)
    cd = pf.campbell(fam, "Omega", (0.0, 1.0))
    fig = cd.plot(frequencies="all")
    top, bottom = fig.axes
    assert len(top.lines) >= 4 and len(bottom.lines) >= 4
    try:
        frame = cd.to_dataframe()
    except pf.InvalidInputError as exc:
        assert "pandas" in str(exc)
    else:
        assert len(frame) == sum(len(b.p) for b in cd.branches)
    assert all(np.all(np.isfinite(b.damping_ratio)) for b in cd.branches)
