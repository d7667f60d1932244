"""Exceptional points: locate_ep, find_eps and track_ep against the paper's closed forms and exact numerics."""

import numpy as np
import pytest

import pathfollow as pf
from problems import rotor6, shaft, string

BRANCHES = {(b.s, b.alpha, b.epsilon): b for b in rotor6.unperturbed_branches()}


def slope(amplitudes, errors):
    return np.polyfit(np.log(amplitudes), np.log(errors), 1)[0]


def companion_eigenvalues(fam, values):
    K, C, M = fam.matrices(values)
    n = K.shape[0]
    return np.linalg.eigvals(
        np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    )


def assert_is_ep(fam, ep):
    """Independent check: the companion matrix has two eigenvalues within sqrt(eps) of ep.eigenvalue, one
    eigenvector."""
    assert ep.success and ep.defective and ep.residual <= 1e-10
    z = companion_eigenvalues(fam, ep.params)
    near = np.sort(np.abs(z - ep.eigenvalue))
    assert near[1] <= 1e-6 * max(1, abs(ep.eigenvalue)) < near[2]
    L = fam.matrix(ep.eigenvalue, ep.params)
    s = np.linalg.svd(L, compute_uv=False)
    assert s[-1] <= 1e-10 * s[0] and s[-2] >= 1e-6 * s[0]


@pytest.mark.parametrize("k1, k2", [((1, 1, 1), (2, 1, -1)), ((1, 1, 1), (1, 1, -1))])
def test_rotor_eps_converge_to_cf1_in_few_newton_iterations(k1, k2):
    fam = rotor6.family()
    b1, b2 = BRANCHES[k1], BRANCHES[k2]
    amplitudes = np.array([4e-3, 2e-3, 1e-3])
    errors = []
    for t in amplitudes:
        paper = rotor6.exceptional_points(b1, b2, delta=t, nu=2 * t)
        lam0 = 1j * rotor6.crossing(b1, b2)[1]
        for Omega, kappa in paper:
            ep = pf.locate_ep(
                fam, {"Omega": Omega, "kappa": kappa, "lambda": lam0}, ("Omega", "kappa"), {"delta": t, "nu": 2 * t}
            )
            assert_is_ep(fam, ep)
            assert ep.iterations <= 8
            errors.append(abs(ep.params["Omega"] - Omega) + abs(ep.params["kappa"] - kappa))
    errors = np.array(errors).reshape(3, 2).max(axis=1)
    assert slope(amplitudes, errors) == pytest.approx(2.0, abs=0.15)


def test_newton_converges_quadratically():
    fam = rotor6.family()
    ep = pf.locate_ep(
        fam, {"Omega": 0.67, "kappa": 0.016, "lambda": 1.67j}, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02}
    )
    h = np.array(ep.residual_history)
    assert ep.success and h[-1] <= 1e-13
    k = np.flatnonzero((h[:-1] < 1e-3) & (h[1:] > 1e-14))  # iterations in the quadratic regime
    assert all(h[i + 1] <= 100 * h[i] ** 2 / h[0] + 1e-14 for i in k)


@pytest.mark.parametrize("kind", ["circulatory", "dissipative"])
def test_shaft_eps_converge_to_cf3(kind):
    fam = shaft.family()
    amplitudes = np.array([0.08, 0.04, 0.02])
    errors = []
    for a in amplitudes:
        if kind == "circulatory":  # beta N with N = [[0, 1], [-1, 0]]: n_12 = 1; K_11 = diag(0, 1)
            fixed = {"beta": a}
            paper = rotor6.exceptional_points_at_rest(
                1, nu=a, K=np.diag([0.0, 1.0]), N=np.array([[0, 1.0], [-1, 0]]), n=1
            )
        else:  # D = diag(mu1, mu2), delta = 1
            fixed = {"mu1": a, "mu2": 2 * a}
            paper = rotor6.exceptional_points_at_rest(1, delta=1.0, D=np.diag([a, 2 * a]), n=1)
        for Omega, kappa in paper:
            ep = pf.locate_ep(fam, {"Omega": Omega, "kappa": kappa, "lambda": 2j}, ("Omega", "kappa"), fixed)
            assert_is_ep(fam, ep)
            errors.append(abs(ep.params["Omega"] - Omega) + abs(ep.params["kappa"] - kappa))
    assert max(errors) <= 1e-12  # (cf3) is exact for the two-mode shaft; tests/test_rest_expansions.py has the orders


@pytest.mark.parametrize("n, m, mu_ratio", [(1, 2, 0.0), (1, 3, 0.0), (2, 3, 0.1), (1, 2, 0.2)])
def test_string_eps_converge_to_s16_and_s18_as_damping_vanishes(n, m, mu_ratio):
    fam = string.family()
    Omega0, omega0 = string.crossing(n, 1, m, -1)
    ds = np.array([0.04, 0.02, 0.01])
    errors, lam_errors = [], []
    for d in ds:
        mu = mu_ratio * d
        for Omega, k in sorted(string.exceptional_points(n, m, 1, d, mu)):
            ep = pf.locate_ep(fam, {"Omega": Omega, "k": k, "lambda": 1j * omega0}, ("Omega", "k"), {"d": d, "mu": mu})
            assert ep.success and ep.residual <= 1e-10
            errors.append(abs(ep.params["Omega"] - Omega) + abs(ep.params["k"] - k))
            if mu == 0:
                lam_errors.append(np.min(np.abs(string.ep_eigenvalues(n, m, d) - ep.eigenvalue)))
    assert slope(ds, np.array(errors).reshape(3, 2).max(axis=1)) == pytest.approx(2.0, abs=0.2)
    if lam_errors:
        assert slope(ds, np.array(lam_errors).reshape(3, 2).max(axis=1)) == pytest.approx(2.0, abs=0.2)


def test_real_eps_of_fig1_rotor_on_the_speed_line():
    # the Fig. 1 rotor meets real EPs (real double eigenvalues) between Omega = 0.9 and 2.1: locate them in Omega alone
    fam = rotor6.family()
    cd = pf.campbell(fam, "Omega", (0.0, 2.5), fixed=rotor6.FIG1, window=(-2.5, 2.5))
    found = {}
    for br in cd.branches:
        for e in br.exceptional_points:
            if abs(e.eigenvalue.imag) < 1e-6:
                ep = pf.locate_ep(fam, {"Omega": e.p, "lambda": e.eigenvalue.real}, ("Omega",), rotor6.FIG1)
                assert_is_ep(fam, ep)
                assert np.isreal(ep.eigenvalue) and np.isrealobj(ep.eigenvector)
                assert ep.params["Omega"] == pytest.approx(e.p, abs=1e-7)
                found[round(ep.params["Omega"], 8)] = ep
    assert len(found) == 6


def test_splitting_coefficient_predicts_the_square_root_law():
    fam = rotor6.family()
    ep = pf.locate_ep(
        fam, {"Omega": 0.67, "kappa": 0.016, "lambda": 1.67j}, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02}
    )
    steps = np.array([1e-5, 1e-6, 1e-7])
    errors = []
    for h in steps:
        values = {**ep.params, "Omega": ep.params["Omega"] + h}
        z = companion_eigenvalues(fam, values)
        exact = z[np.argsort(np.abs(z - ep.eigenvalue))[:2]]
        predicted = ep.eigenvalues_near(values)
        errors.append(min(max(abs(exact - predicted)), max(abs(exact - predicted[::-1]))))
        assert errors[-1] < 0.05 * abs(predicted[0] - predicted[1])
    assert slope(steps, errors) == pytest.approx(1.0, abs=0.15)  # the next term of the Puiseux series is O(h)


def test_a_dp_is_not_an_ep_and_far_guesses_fail_clearly():
    fam = rotor6.family()
    at_dp = pf.locate_ep(fam, {"Omega": 2 / 3, "kappa": 0.0, "lambda": 5j / 3}, ("Omega", "kappa"))
    assert not at_dp.success and at_dp.status in ("diverged", "not_converged", "not_defective")
    far = pf.locate_ep(fam, {"Omega": 3.7, "kappa": 0.5, "lambda": 4.4j}, ("Omega", "kappa"), {"delta": 0.1, "nu": 0.2})
    assert not far.success and far.message
    nowhere = pf.locate_ep(fam, {"Omega": 1.0, "lambda": 1j}, ("Omega",))  # no EP on this line
    assert not nowhere.success and nowhere.status in ("diverged", "not_converged", "not_defective")
    with pytest.raises(pf.InvalidInputError, match="guess must hold"):
        pf.locate_ep(fam, {"Omega": 1.0}, ("Omega", "kappa"))
    with pytest.raises(pf.InvalidInputError, match="unknown free"):
        pf.locate_ep(fam, {"Omega": 1.0, "x": 0, "lambda": 1j}, ("Omega", "x"))


def test_casadi_and_assembled_jacobians_agree():
    traced = rotor6.family()
    P, G = rotor6.matrices()
    opaque = pf.QuadraticFamily(  # float() conversions defeat tracing: the assembled Jacobian is used
        np.eye(6),
        lambda Omega=0.0, delta=0.0: 2 * float(Omega) * G + float(delta) * rotor6.D1,
        lambda Omega=0.0, kappa=0.0, nu=0.0: (
            P + float(Omega) ** 2 * (G @ G) + float(kappa) * rotor6.K1 + float(nu) * rotor6.N1
        ),
    )
    guess = {"Omega": 0.67, "kappa": 0.016, "lambda": 1.67j}
    a = pf.locate_ep(traced, guess, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02})
    b = pf.locate_ep(opaque, guess, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02})
    assert pf.jordan.JordanSystem(traced, False).backend == "casadi"
    assert pf.jordan.JordanSystem(opaque, False).backend == "assembled"
    assert a.success and b.success
    assert abs(a.eigenvalue - b.eigenvalue) <= 1e-9 and abs(a.params["Omega"] - b.params["Omega"]) <= 1e-9


def test_sparse_string_eps_converge_to_the_exact_ones():
    d = 0.1
    (Omega, k), _ = sorted(string.exceptional_points(1, 2, 1, d))
    exact = pf.locate_ep(string.family(), {"Omega": Omega, "k": k, "lambda": 4j / 3}, ("Omega", "k"), {"d": d})
    errors = []
    sizes = np.array([200, 400, 800])
    for N in sizes:
        guess = {"Omega": exact.params["Omega"], "k": exact.params["k"], "lambda": exact.eigenvalue}
        ep = pf.locate_ep(string.fd_family(N), guess, ("Omega", "k"), {"d": d})
        assert ep.success and ep.residual <= 1e-10 and ep.iterations <= 8
        errors.append(abs(ep.params["Omega"] - exact.params["Omega"]) + abs(ep.eigenvalue - exact.eigenvalue))
    assert slope(sizes, errors) == pytest.approx(-2.0, abs=0.2)  # second-order finite differences


def test_find_eps_rotor_attributes_every_ep_to_its_dp():
    fam = rotor6.family()
    t = 0.002
    res = pf.find_eps(
        fam, ("Omega", "kappa"), {"delta": t, "nu": 2 * t}, {"Omega": (0.0, 2.0), "frequency": (0.0, 8.0)}
    )
    for dp in res.diabolical_points:
        assert dp.eps or dp.note, "a DP that produces no EP says why"
    for k1, k2 in [((1, 1, 1), (2, 1, -1)), ((1, 1, 1), (1, 1, -1))]:
        b1, b2 = BRANCHES[k1], BRANCHES[k2]
        Omega0, omega0 = rotor6.crossing(b1, b2)
        dp = next(
            d
            for d in res.diabolical_points
            if abs(d.params["Omega"] - Omega0) < 1e-8 and abs(d.eigenvalue - 1j * omega0) < 1e-8
        )
        assert len(dp.eps) == 2 and all(ep.parent is dp for ep in dp.eps)
        for ep, (Omega, kappa) in zip(
            sorted(dp.eps, key=lambda e: e.params["Omega"]), sorted(rotor6.exceptional_points(b1, b2, t, 2 * t))
        ):
            assert_is_ep(fam, ep)
            assert abs(ep.params["Omega"] - Omega) + abs(ep.params["kappa"] - kappa) <= 50 * t**2
    # crossings with a vanishing coupling block (K_23 = 0) and the real double eigenvalues at critical speeds produce
    # none
    vanishing = next(d for d in res.diabolical_points if abs(d.params["Omega"] - 0.6) < 1e-8)
    assert not vanishing.eps and "coupling" in vanishing.note
    critical = [d for d in res.diabolical_points if abs(d.eigenvalue) < 1e-8]
    assert critical and all("real double eigenvalue" in d.note for d in critical)


def test_find_eps_string_with_homotopy_when_the_perturbation_is_not_small():
    fam = string.family(n_max=3)
    res = pf.find_eps(fam, ("Omega", "k"), {"d": 0.3}, {"Omega": (0.15, 0.55), "frequency": (1.0, 2.6)})
    nodes = sorted((round(d.params["Omega"], 8), round(d.eigenvalue.imag, 8)) for d in res.diabolical_points)
    expected = []
    for n in (1, 2, 3):
        for m in (1, 2, 3):
            node = string.crossing(n, 1, m, -1)
            if node and 0.15 <= node[0] <= 0.55 and 1.0 <= node[1] <= 2.6:
                expected.append((round(node[0], 8), round(node[1], 8)))
    assert nodes == sorted(set(expected))
    for dp in res.diabolical_points:
        assert len(dp.eps) == 2, dp.note
        for ep in dp.eps:
            assert ep.success and ep.residual <= 1e-10 and ep.parent is dp


def test_track_ep_string_damping_to_zero_reaches_the_parent_dp():
    fam = string.family()
    n, m = 1, 2
    Omega0, omega0 = string.crossing(n, 1, m, -1)
    (Omega, k), _ = sorted(string.exceptional_points(n, m, 1, 0.3))
    ep = pf.locate_ep(fam, {"Omega": Omega, "k": k, "lambda": 1j * omega0}, ("Omega", "k"), {"d": 0.3})
    curve = pf.track_ep(fam, ep, "d", (0.3, 0.0))
    assert curve.status == "dp" and curve.endpoint is not None
    assert (
        abs(curve.endpoint["d"]) <= 1e-4
        and abs(curve.endpoint["Omega"] - Omega0) <= 1e-4
        and abs(curve.endpoint["k"]) <= 1e-4
    )
    assert np.all(curve.residual <= 1e-10) and np.all(np.diff(curve.params["d"]) < 0)
    # along the curve the EP follows (s16) with an O(d^2) error
    d = curve.params["d"]
    pick = [int(np.argmin(np.abs(d - v))) for v in (0.08, 0.04, 0.02)]
    errors = [
        min(
            abs(curve.params["Omega"][i] - a) + abs(curve.params["k"][i] - b)
            for a, b in string.exceptional_points(n, m, 1, d[i])
        )
        for i in pick
    ]
    assert slope(d[pick], errors) == pytest.approx(2.0, abs=0.2)


def test_track_ep_bad_input():
    fam = shaft.family()
    ep = pf.locate_ep(fam, {"Omega": 0.0, "kappa": 0.4, "lambda": 2.05j}, ("Omega", "kappa"), {"beta": 0.2})
    with pytest.raises(pf.InvalidInputError, match="free parameter"):
        pf.track_ep(fam, ep, "kappa", (0.2, 0.1))
    with pytest.raises(pf.InvalidInputError, match="unknown parameter"):
        pf.track_ep(fam, ep, "gamma", (0.2, 0.1))
    curve = pf.track_ep(fam, ep, "beta", (0.2, 0.1))
    assert curve.status == "completed" and curve.params["beta"][-1] == pytest.approx(0.1)
    assert np.allclose(curve.params["kappa"], 2 * curve.params["beta"], atol=1e-6)  # cf3 is exact for the shaft


def test_find_eps_continues_from_the_dp_when_newton_from_the_prediction_fails():
    # the doublet 3i of the Fig. 1 rotor: the first-order EPs lie at kappa ~ +-10.9, far from the true ones
    fam = rotor6.family()
    res = pf.find_eps(
        fam, ("Omega", "kappa"), {"delta": 0.1, "nu": 0.2}, {"Omega": (-0.01, 0.01), "frequency": (2.9, 3.1)}
    )
    (dp,) = res.diabolical_points
    assert all(abs(p["kappa"]) > 10 for p in dp.predictions)
    assert len(dp.eps) == 2 and all(ep.found_by == "homotopy" and ep.parent is dp for ep in dp.eps)
    for ep in dp.eps:
        assert_is_ep(fam, ep)
        assert abs(ep.params["kappa"]) < 2


def gyroscopically_stabilised(k1=-1.0, k2=-4.0, g=1.0):
    """``q'' + Omega g J q' + diag(k1, k2) q = 0`` with ``k1, k2 < 0``: statically unstable, stabilised by
    gyroscopic forces. ``mu = lam^2`` solves ``mu^2 + mu (k1 + k2 + g^2 Omega^2) + k1 k2 = 0``, whose roots
    coincide (a Krein collision on the imaginary axis) at ``g Omega = sqrt(-k1) + sqrt(-k2)``, where
    ``lam = i (k1 k2)^(1/4)``."""
    J = np.array([[0.0, -1.0], [1.0, 0.0]])
    fam = pf.QuadraticFamily(np.eye(2), lambda Omega: Omega * g * J, np.diag([k1, k2]))
    return fam, (np.sqrt(-k1) + np.sqrt(-k2)) / g, 1j * (k1 * k2) ** 0.25


def test_krein_collision_on_the_speed_line_is_a_codimension_one_ep():
    fam, Omega_ep, lam_ep = gyroscopically_stabilised()
    ep = pf.locate_ep(fam, {"Omega": Omega_ep * 1.01, "lambda": lam_ep * 1.01 + 0.001}, ("Omega",))
    assert ep.success and ep.defective
    assert abs(ep.params["Omega"] - Omega_ep) <= 1e-12 * Omega_ep and abs(ep.eigenvalue - lam_ep) <= 1e-10
    assert ep.residual_history[-1] <= 1e-12 and ep.iterations <= 12


def test_ep_of_a_pt_symmetric_dimer():
    # L = lam I - A(k), A = [[i g, k], [k, -i g]]: lam = +-sqrt(k^2 - g^2), an EP at k = g, lam = 0
    g = 0.7
    fam = pf.PolynomialFamily([lambda k: -np.array([[1j * g, k], [k, -1j * g]]), np.eye(2)])
    ep = pf.locate_ep(fam, {"k": 0.75, "lambda": 0.05}, ("k",))
    assert ep.success and abs(ep.params["k"] - g) <= 1e-12 and abs(ep.eigenvalue) <= 1e-10


def test_the_rotor_formulas_name_parallel_branches():
    # mypy found it: crossing() is None for parallel branches, and the formulas unpacked it (a TypeError)
    b1, b2 = rotor6.UnperturbedBranch(1, 1, 1, 1.0), rotor6.UnperturbedBranch(1, -1, 1, 1.0)
    assert rotor6.crossing(b1, b2) is None
    for formula in (rotor6.coefficients, rotor6.exceptional_points, rotor6.cf2):
        with pytest.raises(pf.InvalidInputError, match="parallel"):
            formula(b1, b2, delta=0.01, nu=0.02)
    with pytest.raises(pf.InvalidInputError, match="parallel"):
        rotor6.sensitivity(b1, b2, 0.5, kappa=0.1)
