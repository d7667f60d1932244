"""Newton's starting points at the EPs a DP unfolds into (:mod:`pathfollow.projectedep`: the first-order
predictions refined on the family projected onto the DP's eigenvectors and their first-order responses),
against EPs located independently: dense ``eig`` of the companion matrix where the projection is the whole
space (the paper's rotor, n = 6), and bordered Newton on the full 400-DOF finite-element rotor (its EPs are
checked against the dense companion in ``test_bordered_ep.py``), with the order of the starts' error in the
perturbation's amplitude.
"""

import numpy as np
import scipy.linalg as sla
from test_find_eps_kinds import complex_family

import pathfollow as pf
from pathfollow.projectedep import refined_predictions
from problems import rotor6

PLANE = ("Omega", "asym")


def _pair(fam, values, lam):
    """The two eigenvalues nearest ``lam`` of the dense companion matrix at ``values``."""
    K, C, M = (np.asarray(A) for A in fam.matrices(fam.resolve(values)))
    n = len(K)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    w = sla.eigvals(A)
    return w[np.argsort(np.abs(w - lam))[:2]]


def test_a_projection_onto_the_whole_space_starts_on_the_eps():
    # rotor6 has 6 DOF and the projection 10 directions: the projected family is the family, its EPs are exact
    fam = rotor6.family()
    fixed = {"delta": 0.01, "nu": 0.02}
    search = pf.find_eps(fam, ("Omega", "kappa"), fixed, {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)}, progress=False)
    (dp,) = search.diabolical_points
    assert len(dp.starts) == len(dp.predictions) == 2
    for start, prediction in zip(dp.starts, dp.predictions):
        a, b = _pair(fam, {**fixed, "Omega": start["Omega"], "kappa": start["kappa"]}, start["lambda"])
        assert abs(a - b) <= 1e-6  # split by rounding only (its square root, at an EP)
        assert abs((a + b) / 2 - start["lambda"]) <= 1e-9
        c, d = _pair(fam, {**fixed, "Omega": prediction["Omega"], "kappa": prediction["kappa"]}, prediction["lambda"])
        assert abs(c - d) >= 1e-3  # first order is not on the EP
    assert all(ep.iterations <= 1 for ep in search)


def test_callable_complex_coefficients_are_projected_at_each_value():
    # a family with complex callable coefficients (not Linear: projected anew at each parameter value); its EPs in
    # closed form at (x, y) = +-(-c2, c1), lam = i w0, where first order is off by the rounding of its conic solve
    fam, (c1, c2) = complex_family(1.0), (0.05, 0.02)
    search = pf.find_eps(
        fam, ("x", "y"), {"c1": c1, "c2": c2}, {"x": (-0.5, 0.5), "frequency": (0.5, 1.5)}, progress=False
    )
    (dp,) = search.diabolical_points
    got = sorted((s["x"], s["y"]) for s in dp.starts)
    assert np.allclose(got, sorted([(-c2, c1), (c2, -c1)]), rtol=0, atol=1e-13)
    assert all(abs(s["lambda"] - 1j) <= 1e-13 for s in dp.starts)


def test_refined_starts_err_like_the_fourth_power_of_the_amplitude(fe_rotor_eps):
    # first order errs like the square of the damping's amplitude t; the projection keeps the response to it
    # inside its space to first order, and its EPs err like t^4 (measured slope 4.0-4.4)
    fam, search = fe_rotor_eps
    (dp,) = search.diabolical_points
    amplitudes = np.array([0.5, 0.35, 0.25])
    first, refined = [], []
    for t in amplitudes:
        predictions = dp.unfolding.exceptional_points(PLANE, {"damping": t, "kc": 0.0})
        starts = refined_predictions(fam, dp.unfolding, PLANE, {**dp.params, "damping": t}, predictions, ["damping"])
        eps = [pf.locate_ep(fam, s, PLANE, {"damping": t}) for s in starts]
        assert all(ep.success for ep in eps)
        found = [ep.params["Omega"] for ep in eps]
        first.append(max(min(abs(g["Omega"] - x) for x in found) for g in predictions))
        refined.append(max(min(abs(g["Omega"] - x) for x in found) for g in starts))
    slope = lambda e: np.polyfit(np.log(amplitudes), np.log(e), 1)[0]
    assert 1.7 <= slope(first) <= 2.3
    assert slope(refined) >= 3.3
    assert refined[0] <= 1e-3 * first[0]


def test_the_rotor_eps_are_two_newton_steps_from_their_starts(fe_rotor_eps):
    _, search = fe_rotor_eps
    assert len(search) == 2 and all(ep.success and ep.iterations <= 2 for ep in search)
