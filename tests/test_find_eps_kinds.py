"""find_eps at every kind of DP, against independent references.

* Real DPs of real families: the first-order curves are the bubble boundaries (c5); the real EPs returned
  are checked by brute-force ``numpy.linalg.eig`` of the companion matrix (a real double eigenvalue, and
  the pair switching between real and complex across it), and against the closed form of a 2 x 2 model
  whose real EPs lie on a circle.
* Complex families: ``lam I - A`` with ``A = i w0 I + [[p, q], [q, -p]]``, ``p = x + i c1``, ``q = y + i c2``,
  whose eigenvalues are ``i w0 +- sqrt(p^2 + q^2)``: EPs exactly where ``p = +-i q``, i.e. at
  ``(x, y) = (-c2, c1)`` and ``(c2, -c1)`` with ``lambda = i w0`` (derived by hand).
* DPs on the window's edges: the closed form (p5) of the rotor's crossings and its doublets at rest,
  EPs against (cf1).
* Failures are reported per DP (status, note), never raised: the rotor with ``delta = 1e6``.
"""

import numpy as np
import pytest

import pathfollow as pf
from problems import rotor6

BRANCHES = {(b.s, b.alpha, b.epsilon): b for b in rotor6.unperturbed_branches()}


def companion_eigenvalues(fam, values):
    K, C, M = fam.matrices(fam.resolve(values))
    n = K.shape[0]
    return np.linalg.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))


def pair(fam, values, lam):
    z = companion_eigenvalues(fam, values)
    return z[np.argsort(np.abs(z - lam))[:2]]


def assert_is_real_ep(fam, ep):
    """A real double eigenvalue with one eigenvector, by eig and SVD of the exact matrices."""
    assert ep.success and ep.defective and ep.free == ("Omega",) and ep.eigenvalue.imag == 0
    near = np.sort(np.abs(companion_eigenvalues(fam, ep.params) - ep.eigenvalue))
    assert near[1] <= 1e-6 < near[2]
    s = np.linalg.svd(fam.matrix(ep.eigenvalue, ep.params), compute_uv=False)
    assert s[-1] <= 1e-10 * s[0] and s[-2] >= 1e-6 * s[0]


def real_family(n_extra=True):
    """``lam I - B``, ``B = [[x, y + b + a], [y + b - a, -x]]`` (+ a decoupled mode): eigenvalues
    ``+- sqrt(x^2 + (y + b)^2 - a^2)``, real EPs on the circle ``x^2 + (y + b)^2 = a^2`` (lambda = 0)."""

    def A0(x=0.0, y=0.0, a=0.0, b=0.0):
        B = np.zeros((4, 4))
        B[:2, :2] = [[x, y + b + a], [y + b - a, -x]]
        B[2, 2], B[3, 3] = 3 + x, -3 + 2 * x
        return -B

    return pf.PolynomialFamily([A0, np.eye(4)])


def complex_family(w0):
    def A0(x=0.0, y=0.0, c1=0.0, c2=0.0):
        p, q = x + 1j * c1, y + 1j * c2
        B = np.zeros((4, 4), complex)
        B[:2, :2] = [[1j * w0 + p, q], [q, 1j * w0 - p]]
        B[2, 2], B[3, 3] = 3j + 2 * x, -3j - x
        return -B

    return pf.PolynomialFamily([A0, np.eye(4)])


# ------------------------------------------------------------------------------------------------ real DPs
def test_rotor_critical_speed_unfolds_into_the_bubble_boundaries_c5():
    fam = rotor6.family()
    uf = pf.unfold(fam, {"Omega": 1.0}, 0.0)
    values = {"delta": 0.1, "nu": 0.2}
    assert uf.is_real(["Omega", "kappa", "delta", "nu"])
    assert uf.exceptional_points(("Omega", "kappa"), values) == []  # no isolated EP: a real discriminant
    slopes = rotor6.bubble_boundaries(BRANCHES[(1, 1, -1)], BRANCHES[(1, -1, 1)])
    for h in (0.1, -0.03):
        points = uf.real_exceptional_points(("Omega", "kappa"), values, h)
        assert sorted(p["Omega"] - 1 for p in points) == pytest.approx(sorted(h / s for s in slopes), abs=1e-12)
        assert all(p["kappa"] == h and p["lambda"] == pytest.approx(-0.1, abs=1e-12) for p in points)  # -nu/2
    assert not pf.unfold(fam, {"Omega": 2 / 3}, 5j / 3).is_real(["Omega", "kappa", "delta", "nu"])


@pytest.mark.parametrize("fixed", [{"nu": 0.2}, {"delta": 0.1, "nu": 0.2}])
def test_rotor_critical_speed_real_eps_on_the_base_line(fixed):
    fam = rotor6.family()
    res = pf.find_eps(fam, ("Omega", "kappa"), fixed, {"Omega": (0.9, 1.1), "frequency": (-0.5, 0.5)}, progress=False)
    (dp,) = res.diabolical_points
    assert dp.kind == "real" and dp.status == "ok" and dp.success and "curves" in dp.note
    assert res.status == "ok" and res.success and len(res) == 0 and res.real_eps == dp.eps
    assert len(dp.eps) == 2 and all(ep.parent is dp and ep.found_by == "newton" for ep in dp.eps)
    for ep in dp.eps:
        assert_is_real_ep(fam, ep)
        assert ep.params["kappa"] == 0
        # brute force along the base line: the pair near the EP is real on one side, a conjugate pair on the other
        h = 1e-6
        real = [np.all(np.abs(pair(fam, {**fixed, "Omega": ep.params["Omega"] + s * h}, ep.eigenvalue).imag) < 1e-12)
                for s in (-1, 1)]
        assert real[0] != real[1]
    record = next(r for r in res.summary() if r["kind"] == "real")
    assert record["status"] == "ok" and record["eps"] == 2


def test_rotor_critical_speed_with_damping_alone_stays_a_dp():
    # delta D enters L only through lam D: at lam = 0 nothing splits the DP (brute force: a 2-d null space)
    fam = rotor6.family()
    s = np.linalg.svd(fam.matrix(0.0, fam.resolve({"Omega": 1.0, "delta": 0.1})), compute_uv=False)
    assert s[-2] <= 1e-12 * s[0]
    res = pf.find_eps(fam, ("Omega", "kappa"), {"delta": 0.1}, {"Omega": (0.9, 1.1), "frequency": (-0.5, 0.5)}, progress=False)
    (dp,) = res.diabolical_points
    assert dp.kind == "real" and dp.status == "no_ep_predicted" and not dp.eps
    assert "does not split" in dp.note and res.status == "ok"


@pytest.mark.parametrize("a, b", [(0.05, 0.0), (0.05, 0.1), (0.05, -0.1)])
def test_real_dp_closed_form_circle(a, b):
    fam = real_family()
    res = pf.find_eps(fam, ("x", "y"), {"a": a, "b": b}, {"x": (-0.5, 0.5), "frequency": (-0.5, 0.5)}, progress=False)
    (dp,) = res.diabolical_points
    assert dp.kind == "real" and dp.status == "ok" and abs(dp.params["x"]) <= 1e-12 and dp.eigenvalue == pytest.approx(0)
    if abs(b) < a:  # the circle crosses the base line y = 0 at x = +-sqrt(a^2 - b^2)
        expected = [(-np.sqrt(a * a - b * b), 0.0, "newton"), (np.sqrt(a * a - b * b), 0.0, "newton")]
    else:  # it turns back before it: the point of the circle nearest the line, (0, -b + a sign b)
        expected = [(0.0, -b + np.copysign(a, b), "fold")]
    got = sorted((ep.params["x"], ep.params["y"], ep.found_by) for ep in dp.eps)
    assert len(got) == len(expected)
    for (x, y, how), (xe, ye, he) in zip(got, expected):
        assert abs(x - xe) <= 1e-7 and abs(y - ye) <= 1e-9 and how == he
    for ep in dp.eps:
        assert ep.success and ep.defective and abs(ep.eigenvalue) <= 1e-9


# ------------------------------------------------------------------------------------------------ complex families
@pytest.mark.parametrize("w0", [1.0, 0.0])
def test_complex_family_eps_closed_form(w0):
    fam = complex_family(w0)
    c1, c2 = 0.05, 0.02
    res = pf.find_eps(fam, ("x", "y"), {"c1": c1, "c2": c2}, {"x": (-0.5, 0.5), "frequency": (w0 - 0.5, w0 + 0.5)},
                      progress=False)
    assert pf.jordan.JordanSystem(fam, False).backend == "assembled"  # complex coefficients: not traced
    (dp,) = res.diabolical_points
    assert dp.kind == "complex" and dp.status == "ok" and dp.eigenvalue == pytest.approx(1j * w0, abs=1e-9)
    got = sorted((ep.params["x"], ep.params["y"]) for ep in dp.eps)
    assert np.allclose(got, sorted([(-c2, c1), (c2, -c1)]), atol=1e-9)
    for ep in dp.eps:
        assert ep.success and ep.parent is dp and abs(ep.eigenvalue - 1j * w0) <= 1e-9
        z = np.linalg.eigvals(-fam.matrices(ep.params)[0])
        assert np.sort(np.abs(z - 1j * w0))[1] <= 1e-6


# ------------------------------------------------------------------------------------------------ the window's edges
@pytest.mark.parametrize("where", ["end", "start"])
def test_dp_on_the_window_edge_is_found_and_unfolded(where):
    fam = rotor6.family()
    t = 0.002
    b1, b2 = BRANCHES[(1, 1, 1)], BRANCHES[(2, 1, -1)]
    Omega0, omega0 = rotor6.crossing(b1, b2)
    span = (0.5, Omega0) if where == "end" else (Omega0, 0.8)
    res = pf.find_eps(fam, ("Omega", "kappa"), {"delta": t, "nu": 2 * t}, {"Omega": span, "frequency": (1.0, 2.0)},
                      progress=False)
    (dp,) = res.diabolical_points
    assert abs(dp.params["Omega"] - Omega0) <= 1e-9 and abs(dp.eigenvalue - 1j * omega0) <= 1e-9
    assert dp.status == "ok" and len(dp.eps) == 2
    for ep, (O, k) in zip(sorted(dp.eps, key=lambda e: e.params["Omega"]), sorted(rotor6.exceptional_points(b1, b2, t, 2 * t))):
        assert abs(ep.params["Omega"] - O) + abs(ep.params["kappa"] - k) <= 50 * t**2


def test_doublets_at_rest_on_the_window_edge():
    fam = rotor6.family()
    t = 0.002
    res = pf.find_eps(fam, ("Omega", "kappa"), {"delta": t, "nu": 2 * t}, {"Omega": (0.0, 0.1), "frequency": (0.5, 7.0)},
                      progress=False)
    at_rest = sorted(dp.eigenvalue.imag for dp in res.diabolical_points if abs(dp.params["Omega"]) <= 1e-12)
    assert at_rest == pytest.approx([1.0, 3.0, 6.0], abs=1e-9)  # the doublets i omega_s of (i5) at Omega = 0
    dp = next(d for d in res.diabolical_points if abs(d.eigenvalue - 1j) <= 1e-9)
    assert dp.status == "ok" and len(dp.eps) == 2
    paper = rotor6.exceptional_points(BRANCHES[(1, 1, 1)], BRANCHES[(1, 1, -1)], t, 2 * t)
    for ep in dp.eps:
        assert min(abs(ep.params["Omega"] - O) + abs(ep.params["kappa"] - k) for O, k in paper) <= 50 * t**2
    for d in res.diabolical_points:
        assert d.success and (d.eps or d.note)


# ------------------------------------------------------------------------------------------------ failures, progress
def test_huge_damping_ends_with_per_dp_notes_not_a_crash():
    fam = rotor6.family()
    res = pf.find_eps(fam, ("Omega", "kappa"), {"delta": 1e6, "nu": 0.2}, {"Omega": (0.0, 2.5), "frequency": (0.0, 10.0)},
                      progress=False)
    assert res.diabolical_points and res.status == "incomplete" and not res.success and "failed at" in res.message
    for dp in res.diabolical_points:
        assert dp.status in pf.epsearch.DP_STATUSES
        if dp.status != "ok":
            assert dp.note
    failed = [r for r in res.summary() if r["status"] in ("not_found", "not_unfolded")]
    assert failed and all(r["message"] for r in failed)


@pytest.mark.parametrize("progress", [True, False])
def test_progress_bar_over_the_dps(progress, capsys):
    fam = complex_family(1.0)
    pf.find_eps(fam, ("x", "y"), {"c1": 0.05, "c2": 0.02}, {"x": (-0.5, 0.5)}, progress=progress)
    err = capsys.readouterr().err
    assert ("EPs from DPs" in err) == progress
