"""EPs of sparse families by Newton on the minimally augmented system (:mod:`pathfollow.borderedep`).

References the code does not produce:

* a damped chain in SI units, ``M q'' + c q' + K q = 0`` with ``K`` the stiffness of ``n`` masses on springs
  (1e6 N/m): its modes decouple, ``lam^2 + c lam + mu_j = 0`` with ``mu_j = 4 k/m sin^2(j pi / (2 (n + 1)))``,
  so the damping at which mode ``j`` turns overdamped, ``c_j = 2 sqrt(mu_j)`` (``lam = -sqrt(mu_j)``), is a
  real EP in closed form;
* the same chain with a complex damping coefficient, ``lam^2 + (c + i g) lam + mu_j``: a non-real family whose
  EPs in the (c, g) plane are where ``(c + i g)^2 = 4 mu_j``, at ``c = c_j``, ``g = 0``;
* the finite-element rotor of ``fe_rotor.scale_rotor`` in SI units: dense eig of its companion matrix at the
  located EP (two eigenvalues meet, split by the square root of the rounding, their mean on the EP), and the
  dense Jordan-chain Newton on the same matrices;
* the order of the EP: the eigenvalues near it split like the square root of the distance (slope 1/2).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

import pathfollow as pf
from problems import fe_rotor

K_SPRING, MASS = 1e6, 2.0  # N/m, kg


def chain(n: int) -> tuple[sp.csr_matrix, sp.csr_matrix, np.ndarray]:
    """Mass and stiffness of ``n`` masses between springs fixed at both ends, and the modal ``mu_j``."""
    K = K_SPRING * sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1], format="csr")
    mu = 4 * K_SPRING / MASS * np.sin(np.arange(1, n + 1) * np.pi / (2 * (n + 1))) ** 2
    return MASS * sp.identity(n, format="csr"), K, mu


@pytest.mark.parametrize("j", [0, 7, 40])
def test_overdamping_thresholds_of_a_damped_chain_are_located_to_closed_form(j):
    n = 1500
    M, K, mu = chain(n)
    fam = pf.QuadraticFamily(M, lambda c=0.0: c * M, K)
    c_j, lam_j = 2 * np.sqrt(mu[j]), -np.sqrt(mu[j])
    ep = pf.locate_ep(fam, {"c": c_j * (1 + 2e-3), "lambda": lam_j * (1 - 3e-3)}, ("c",))
    assert ep.success and ep.defective, ep.message
    assert abs(ep.params["c"] - c_j) <= 1e-10 * c_j
    assert abs(ep.eigenvalue - lam_j) <= 1e-8 * abs(lam_j)
    assert abs(ep.eigenvalue.imag) == 0.0  # a real EP of a real family: real unknowns
    L = fam.matrix(ep.eigenvalue, ep.params)
    u, v = ep.eigenvector, ep.generalized_eigenvector
    assert np.linalg.norm(L @ u) <= 1e-12 * sp.linalg.norm(L, 1) * np.linalg.norm(u)
    w = ep.left_eigenvector  # (from the last bordered LU: W^T L = -G c^H)
    assert np.linalg.norm(L.conj().T @ w) <= 1e-12 * sp.linalg.norm(L, 1) * np.linalg.norm(w)
    assert np.linalg.norm(L @ v + fam.dlam(ep.eigenvalue, ep.params) @ u) <= 1e-12 * sp.linalg.norm(
        L, 1
    ) * np.linalg.norm(v)


def test_a_complex_ep_of_a_non_real_sparse_family_in_two_parameters():
    n = 800
    M, K, mu = chain(n)
    fam = pf.QuadraticFamily(M, lambda c=0.0, g=0.0: (c + 1j * g) * M, K)
    j = 3
    c_j, lam_j = 2 * np.sqrt(mu[j]), -np.sqrt(mu[j])
    ep = pf.locate_ep(fam, {"c": c_j * 1.003, "g": 0.02 * c_j, "lambda": lam_j * (1 + 0.01j)}, ("c", "g"))
    assert ep.success and ep.defective, ep.message
    assert abs(ep.params["c"] - c_j) <= 1e-10 * c_j and abs(ep.params["g"]) <= 1e-10 * c_j
    assert abs(ep.eigenvalue - lam_j) <= 1e-8 * abs(lam_j)


@pytest.mark.parametrize("c, lam", [(1.0, -0.5 + 66.6j), (50.0, -25.0 + 300.0j), (3000.0, -10.0)])
def test_from_any_guess_an_ep_is_a_true_one_or_a_stated_failure(c, lam):
    M, K, mu = chain(600)
    fam = pf.QuadraticFamily(M, lambda c=0.0: c * M, K)
    ep = pf.locate_ep(fam, {"c": c, "lambda": lam}, ("c",))
    if ep.success:  # then it is one of the closed-form thresholds c = +-2 sqrt(mu_j), lam = -c / 2
        c_ep = ep.params["c"]
        j = int(np.argmin(np.abs(2 * np.sqrt(mu) - abs(c_ep))))
        assert abs(abs(c_ep) - 2 * np.sqrt(mu[j])) <= 1e-9 * abs(c_ep)
        assert abs(ep.eigenvalue + c_ep / 2) <= 1e-8 * abs(c_ep)
    else:
        assert ep.status in ("not_converged", "diverged", "not_defective") and ep.message


@pytest.fixture(scope="module")
def rotor_ep(fe_rotor_eps):
    """An EP of the 400-DOF rotor (SI units: stiffness 1e12 beside masses of order one) from the first-order
    prediction at the isotropic undamped rotor's DP."""
    fam, search = fe_rotor_eps
    (dp,) = search.diabolical_points
    rotor = fe_rotor.scale_rotor(99)
    return rotor, fam, pf.locate_ep(fam, dp.predictions[0], ("Omega", "asym"), {"damping": 1.0})


def _companion(fam, values) -> np.ndarray:
    K, C, M = (A.toarray() for A in fam.matrices(fam.resolve(values)))
    n = len(K)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    return sla.eigvals(A)


def test_the_rotor_ep_is_where_two_eigenvalues_of_the_dense_companion_meet(rotor_ep):
    _, fam, ep = rotor_ep
    assert ep.success and ep.defective, ep.message
    lam = _companion(fam, ep.params)
    near = np.argsort(np.abs(lam - ep.eigenvalue))
    a, b = lam[near[0]], lam[near[1]]
    scale = abs(ep.eigenvalue)
    assert abs(a - b) <= 1e-5 * scale  # split by rounding only (~ sqrt(eps) at an EP)
    assert abs(0.5 * (a + b) - ep.eigenvalue) <= 1e-8 * scale  # their mean is the EP's eigenvalue
    assert abs(lam[near[2]] - ep.eigenvalue) >= 1e-3 * scale  # exactly two meet


def test_the_rotor_ep_agrees_with_dense_jordan_chain_newton(rotor_ep):
    rotor, _, ep = rotor_ep
    dense = rotor.family(sparse=False)
    guess = {**{k: ep.params[k] * (1 + 1e-6) for k in ("Omega", "asym")}, "lambda": ep.eigenvalue * (1 + 1e-6)}
    other = pf.locate_ep(dense, guess, ("Omega", "asym"), {"damping": 1.0}, traced=False)
    assert other.success, other.message
    for k in ("Omega", "asym"):
        assert abs(other.params[k] - ep.params[k]) <= 1e-8 * abs(ep.params[k])
    assert abs(other.eigenvalue - ep.eigenvalue) <= 1e-8 * abs(ep.eigenvalue)


def test_eigenvalues_split_like_the_square_root_of_the_distance_from_the_rotor_ep(rotor_ep):
    _, fam, ep = rotor_ep
    offsets = ep.params["Omega"] * np.array([1e-7, 1e-6, 1e-5])
    splits = []
    for h in offsets:
        lam = _companion(fam, {**ep.params, "Omega": ep.params["Omega"] + h})
        pair = lam[np.argsort(np.abs(lam - ep.eigenvalue))[:2]]
        splits.append(abs(pair[0] - pair[1]))
    slope = np.polyfit(np.log(offsets), np.log(splits), 1)[0]
    assert abs(slope - 0.5) <= 0.05


@pytest.mark.parametrize("free", [("c",), ("c", "g")])
def test_an_ep_curve_of_a_sparse_family_follows_the_closed_form(free):
    """The chain's stiffness scaled by ``s``: the threshold of mode ``j`` is ``c = 2 sqrt(s mu_j)``, ``g = 0``,
    ``lam = -sqrt(s mu_j)``; traced in ``s`` on the minimally augmented system (real unknowns with one free
    parameter, complex ones with two)."""
    M, K, mu = chain(700)
    fam = pf.QuadraticFamily(M, lambda c=0.0, g=0.0: (c + 1j * g) * M, lambda s=1.0: s * K)
    j = 2
    guess = {"c": 2 * np.sqrt(mu[j]) * 1.001, "g": 0.0, "lambda": -np.sqrt(mu[j]) * 0.999}
    fixed = {"s": 1.0, **({} if "g" in free else {"g": 0.0})}
    ep = pf.locate_ep(fam, {k: guess[k] for k in (*free, "lambda")}, free, fixed)
    assert ep.success, ep.message
    curve = pf.track_ep(fam, ep, "s", (1.0, 2.5))
    assert curve.status == "completed", curve.message
    s = curve.params["s"]
    assert s[-1] == pytest.approx(2.5, abs=1e-12) and len(s) >= 5
    assert np.all(np.abs(curve.params["c"] - 2 * np.sqrt(s * mu[j])) <= 1e-8 * curve.params["c"])
    assert np.all(np.abs(curve.eigenvalue + np.sqrt(s * mu[j])) <= 1e-8 * np.sqrt(s * mu[j]))
    assert np.all(curve.residual <= 1e-10)
