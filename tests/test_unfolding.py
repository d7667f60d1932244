"""First-order unfolding of DPs (p8) against the paper's closed forms and exact eigenvalues."""

import numpy as np
import pytest

import pathfollow as pf
from problems import rotor6, shaft, string

BRANCHES = {(b.s, b.alpha, b.epsilon): b for b in rotor6.unperturbed_branches()}
# (s, alpha, eps), (t, beta, sigma): definite, definite at rest, mixed, vanishing K coupling
ROTOR_CROSSINGS = [((1, 1, 1), (2, 1, -1)), ((1, 1, 1), (1, 1, -1)), ((1, 1, -1), (2, -1, 1)), ((2, 1, -1), (3, 1, -1))]


def exact_pair(fam, values, lam0):
    K, C, M = fam.matrices(values)
    n = K.shape[0]
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    z = np.linalg.eigvals(A)
    return z[np.argsort(np.abs(z - lam0))[:2]]


def pair_distance(a, b):
    return min(max(abs(a[0] - b[0]), abs(a[1] - b[1])), max(abs(a[0] - b[1]), abs(a[1] - b[0])))


def slope(amplitudes, errors):
    return np.polyfit(np.log(amplitudes), np.log(errors), 1)[0]


@pytest.mark.parametrize("k1, k2", ROTOR_CROSSINGS)
def test_rotor_unfolding_is_p12_and_first_order_accurate(k1, k2):
    fam = rotor6.family()
    b1, b2 = BRANCHES[k1], BRANCHES[k2]
    Omega0, omega0 = rotor6.crossing(b1, b2)
    uf = pf.unfold(fam, {"Omega": Omega0}, 1j * omega0)
    amplitudes = np.array([4e-3, 2e-3, 1e-3])
    errors = []
    for t in amplitudes:
        values = {"Omega": Omega0 + 0.7 * t, "kappa": t, "delta": 0.5 * t, "nu": -0.8 * t}
        general = uf.eigenvalues(values)
        paper = rotor6.sensitivity(b1, b2, values["Omega"], values["kappa"], values["delta"], values["nu"])
        assert pair_distance(general, paper) <= 1e-10
        errors.append(pair_distance(general, exact_pair(fam, values, 1j * omega0)))
    assert slope(amplitudes, errors) == pytest.approx(2.0, abs=0.1)


def test_string_unfolding_is_s14_and_first_order_accurate():
    fam = string.family()
    for n, m, eps in [(1, 2, 1), (2, 3, 1), (1, 1, 1)]:
        Omega0, omega0 = string.crossing(n, eps, m, -eps)
        uf = pf.unfold(fam, {"Omega": Omega0}, 1j * omega0)
        for t in (1e-2, 1e-3):
            values = {"Omega": Omega0 + t, "k": t, "d": t, "mu": 0.5 * t}
            assert (
                pair_distance(uf.eigenvalues(values), string.sensitivity(n, m, eps, **values)) <= 1e-8 * t
            )  # T's parameter derivatives are fourth-order differences


@pytest.mark.parametrize("k1, k2", ROTOR_CROSSINGS)
def test_rotor_ep_predictions_are_cf1(k1, k2):
    fam = rotor6.family()
    b1, b2 = BRANCHES[k1], BRANCHES[k2]
    Omega0, omega0 = rotor6.crossing(b1, b2)
    predicted = pf.unfold(fam, {"Omega": Omega0}, 1j * omega0).exceptional_points(
        ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02}
    )
    paper = sorted(rotor6.exceptional_points(b1, b2, 0.01, 0.02))
    assert len(predicted) == len(paper)
    for p, (O, k) in zip(sorted(predicted, key=lambda p: p["Omega"]), paper):
        assert p["Omega"] == pytest.approx(O, abs=1e-12) and p["kappa"] == pytest.approx(k, abs=1e-12)


def test_string_ep_predictions_are_s16_and_s18():
    fam = string.family()
    for n, m, eps, mu in [(1, 2, 1, 0.0), (1, 3, 1, 0.03), (2, 3, 1, 0.0), (1, 1, 1, 0.02)]:
        Omega0, omega0 = string.crossing(n, eps, m, -eps)
        predicted = pf.unfold(fam, {"Omega": Omega0}, 1j * omega0).exceptional_points(
            ("Omega", "k"), {"d": 0.3, "mu": mu}
        )
        paper = sorted(string.exceptional_points(n, m, eps, 0.3, mu))
        assert len(predicted) == 2
        for p, (O, k) in zip(sorted(predicted, key=lambda p: p["Omega"]), paper):
            assert p["Omega"] == pytest.approx(O, abs=1e-10) and p["k"] == pytest.approx(k, abs=1e-10)
            if mu == 0:
                assert np.min(np.abs(string.ep_eigenvalues(n, m, 0.3) - p["lambda"])) <= 1e-10


def test_unfolding_rejects_an_ep():
    fam = shaft.family()
    ep = pf.locate_ep(fam, {"Omega": 0.0, "kappa": 0.4, "lambda": 2.05j}, ("Omega", "kappa"), {"beta": 0.2})
    assert ep.success
    with pytest.raises(pf.PathfollowError, match="not a DP"):
        pf.unfold(fam, ep.params, ep.eigenvalue)
