"""Random gyroscopic families (hypothesis), p_eval semantics, file round trips and bad input."""

import numpy as np
import pytest
import scipy.linalg as sla
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

import pathfollow as pf
from pathfollow import eigsweep
from problems import rotor6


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


def _sweeps(fam, fixed, p_eval, monkeypatch):
    """``sweep_dense`` as it is and with every interval matched one by one (no batched clear-cut matches)."""
    values = {**fam.resolve(fixed, free=("Omega",)), "Omega": p_eval[0]}
    batched = eigsweep.sweep_dense(fam, "Omega", values, p_eval)
    with monkeypatch.context() as m:
        m.setattr(
            eigsweep,
            "_clear_cut",
            lambda lam, *a, **k: (np.zeros((len(lam) - 1, lam.shape[1]), int), np.zeros(len(lam) - 1, bool)),
        )
        one_by_one = eigsweep.sweep_dense(fam, "Omega", values, p_eval)
    return batched, one_by_one


def _assert_same_sweep(batched, one_by_one):
    (lam, U, eps, failure), (lam1, U1, eps1, failure1) = batched, one_by_one
    assert failure is None and failure1 is None
    scale = np.abs(lam1).max()
    assert np.abs(lam - lam1).max() <= 1e-10 * scale  # the same branches, column by column
    assert np.abs(np.abs(np.einsum("kni,kni->ki", U.conj(), U1)) - 1).max() <= 1e-8
    assert len(eps) == len(eps1)
    for e in eps:  # (the same EP of the same pair in both: a real family's mirror EPs share their p)
        assert any(e.branches == e1.branches and abs(e.p - e1.p) <= 1e-10 * max(1.0, abs(e1.p)) for e1 in eps1)


@settings(max_examples=10, deadline=None, derandomize=True)
@given(st.integers(0, 2**31 - 1), st.integers(2, 4), st.booleans())
def test_batched_matches_are_the_one_by_one_matches(seed, n, perturbed):
    """The sweep's clear-cut matches, found for all intervals at once, are those the one-by-one matching makes."""
    with pytest.MonkeyPatch.context() as monkeypatch:
        _assert_same_sweep(
            *_sweeps(_random_gyroscopic(seed, n, perturbed), {}, np.linspace(0.0, 1.5, 101), monkeypatch)
        )


def test_batched_matches_on_the_fig1_rotor(monkeypatch):
    """Twelve branches through six EPs and the veerings between them, at 100 and 400 speeds."""
    for m in (100, 400):
        _assert_same_sweep(*_sweeps(rotor6.family(), rotor6.FIG1, np.linspace(0.0, 8.0, m), monkeypatch))


def test_ep_estimate_converges_at_fourth_order():
    """The zero of the discriminant's interpolating cubic through four values (and the pair's mean there), the
    start of the Jordan-chain Newton, against an analytic pair with a simple zero at p0: error ~ h^4."""
    p0 = 0.3
    D = lambda p: (p - p0) * (1.5 + np.sin(2 * p) + 0.7 * (p - p0))
    mean = lambda p: np.exp(1j * p) + p**2
    errors = []
    hs = np.array([0.08, 0.04, 0.02, 0.01])
    for h in hs:
        x = p0 + h * np.array([-1.3, -0.3, 0.7, 1.7])  # the zero in the second interval, off its middle
        z, at = eigsweep._discriminant_zero(x, D(x), mean(x), 1)
        errors.append((abs(z - p0), abs(at - mean(p0))))
    slopes = np.polyfit(np.log(hs), np.log(np.array(errors)), 1)[0]
    assert np.all(slopes >= 3.5), slopes
