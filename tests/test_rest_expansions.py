"""The paper's expansions (cf4)-(cf9) near the doublet i omega_1 of the rotor at rest, against
exact eigenvalues: leading terms to second order in the perturbation, the branch-cut slopes to
first order, and the square-root touching at the EPs."""

import numpy as np
import pytest

import pathfollow as pf
from problems import rotor6

AMPLITUDES = np.array([0.04, 0.02, 0.01])
RHO = np.sort(np.linalg.eigvalsh(rotor6.K1[:2, :2]))[::-1]
MU = np.sort(np.linalg.eigvalsh(rotor6.D1[:2, :2]))[::-1]


def exact(Omega, kappa=0.0, delta=0.0, nu=0.0):
    """The two eigenvalues nearest i omega_1 = i, from the companion matrix."""
    P, G = rotor6.matrices()
    C = 2 * Omega * G + delta * rotor6.D1
    K = P + Omega**2 * G @ G + kappa * rotor6.K1 + nu * rotor6.N1
    A = np.block([[np.zeros((6, 6)), np.eye(6)], [-K, -C]])
    lam = np.linalg.eigvals(A)
    return lam[np.argsort(abs(lam - 1j))[:2]]


def slope(x, y):
    """The observed order: the first-order formulas must reach at least the order they claim."""
    return np.polyfit(np.log(x), np.log(y), 1)[0]


def kappa_ep(nu):
    return 2 * nu * rotor6.N1[0, 1] / (RHO[0] - RHO[1])


def Omega_ep(delta):
    return delta * (MU[0] - MU[1]) / 4


def test_cf5_avoided_crossing_of_real_parts_at_rest():
    errors = [
        np.max(
            abs(
                np.sort(exact(0.0, 0.5 * kappa_ep(t), nu=t).real)
                - np.sort(rotor6.circulatory_real_parts(1, 0.0, 0.5 * kappa_ep(t), t))
            )
        )
        for t in AMPLITUDES
    ]
    assert slope(AMPLITUDES, errors) >= 1.85


@pytest.mark.parametrize("ratio, order", [(2.0, "imag"), (0.5, "real")])
def test_cf7_cf8_leading_terms_without_stiffness(ratio, order):
    errors = []
    for t in AMPLITUDES:
        Omega = ratio * Omega_ep(t)
        key = (lambda z: z.imag) if order == "imag" else (lambda z: z.real)
        lam, paper = exact(Omega, delta=t), rotor6.dissipative_eigenvalues(1, Omega, 0.0, t)
        errors.append(np.max(abs(lam[np.argsort(key(lam))] - paper[np.argsort(key(paper))])))
    assert slope(AMPLITUDES, errors) >= 1.85


def test_cf4_cf7_cf8_slopes_along_the_branch_cuts():
    """d Re/d Omega (cf4), d Re/d kappa (cf7), d Im/d kappa (cf8): O(1) numbers with O(t) error."""
    h = 1e-7
    errors = {"cf4": [], "cf7": [], "cf8": []}
    for t in AMPLITUDES:
        k = 2 * kappa_ep(t)
        errors["cf4"].append(
            np.max(abs(np.sort(exact(h, k, nu=t).real) - np.sort(rotor6.circulatory_real_parts(1, h, k, t)))) / h
        )
        for name, ratio, key, part in (("cf7", 2.0, np.imag, np.real), ("cf8", 0.5, np.real, np.imag)):
            Omega = ratio * Omega_ep(t)
            d_exact = [part(z[np.argsort(key(z))]) for z in (exact(Omega, h, delta=t), exact(Omega, delta=t))]
            d_paper = [
                part(z[np.argsort(key(z))]) for z in (rotor6.dissipative_eigenvalues(1, Omega, x, t) for x in (h, 0.0))
            ]
            errors[name].append(np.max(abs((d_exact[0] - d_exact[1]) - (d_paper[0] - d_paper[1]))) / h)
    for name, e in errors.items():
        assert slope(AMPLITUDES, e) >= 0.85, name


def test_cf3_locations_and_cf6_cf9_square_root_touching_at_the_eps():
    fam = rotor6.family()
    errors6, errors9, errors3 = [], [], []
    for t in AMPLITUDES:
        ep = pf.locate_ep(fam, {"Omega": 0.0, "kappa": kappa_ep(t), "lambda": 1j}, ("Omega", "kappa"), {"nu": t})
        assert ep.success and abs(ep.params["Omega"]) < 1e-12  # (cf3): the circulatory EP is at rest
        errors3.append(abs(ep.params["kappa"] - rotor6.exceptional_points_at_rest(1, nu=t)[0][1]))
        hs = np.array([1e-9, 1e-8])
        re = [np.max(exact(ep.params["Omega"] + h, ep.params["kappa"], nu=t).real) for h in hs]
        assert slope(hs, re) == pytest.approx(0.5, abs=0.01)
        errors6.append(abs(re[0] - rotor6.circulatory_real_parts(1, hs[0], kappa_ep(t), t)[0]) / np.sqrt(hs[0]))

        ep = pf.locate_ep(
            fam, {"Omega": Omega_ep(t), "kappa": 0.0, "lambda": 1j - t / 2}, ("Omega", "kappa"), {"delta": t}
        )
        assert ep.success
        errors3[-1] += abs(ep.params["Omega"] - rotor6.exceptional_points_at_rest(1, delta=t)[0][0]) + abs(
            ep.params["kappa"]
        )
        split = exact(ep.params["Omega"], ep.params["kappa"] + hs[0], delta=t) - ep.eigenvalue
        paper = rotor6.dissipative_eigenvalues(1, Omega_ep(t), hs[0], t) - rotor6.dissipative_eigenvalues(
            1, Omega_ep(t), 0.0, t
        )
        errors9.append(np.min([np.max(abs(split - p)) for p in (paper, paper[::-1])]) / np.sqrt(hs[0]))
    assert slope(AMPLITUDES, errors3) >= 1.85
    assert slope(AMPLITUDES, errors6) >= 0.85
    assert slope(AMPLITUDES, errors9) >= 0.85
