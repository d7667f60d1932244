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
* The shaft (e1) at its critical speeds ``Omega = +-2, lambda = 0``, against its characteristic polynomial
  ``(lam^2 + mu1 lam + a)(lam^2 + mu2 lam + a + kappa) + (2 Omega lam - beta)^2``, ``a = 4 - Omega^2`` (derived by
  hand). ``L = 0`` (a DP) where ``lam = beta / (2 Omega)``, ``kappa = lam (mu1 - mu2)``, ``Omega^2 = 4 + lam^2 + mu1
  lam``: the circulatory force beta does not split the DP, it moves it. With ``mu1 = mu2 = 0`` it stays on the base
  line ``kappa = 0``, where the polynomial is a sum of two squares: no real eigenvalue, no real EP but the DP. With
  damping the DP leaves the base line and real EPs appear on it, checked against brute-force ``np.roots``.
"""

import numpy as np
import pytest

import pathfollow as pf
from problems import rotor6

BRANCHES = {(b.s, b.alpha, b.epsilon): b for b in rotor6.unperturbed_branches()}


def companion_eigenvalues(fam, values):
    K, C, M = fam.matrices(fam.resolve(values))
    n = K.shape[0]
    return np.linalg.eigvals(
        np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    )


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
        real = [
            np.all(np.abs(pair(fam, {**fixed, "Omega": ep.params["Omega"] + s * h}, ep.eigenvalue).imag) < 1e-12)
            for s in (-1, 1)
        ]
        assert real[0] != real[1]
    record = next(r for r in res.summary() if r["kind"] == "real")
    assert record["status"] == "ok" and record["eps"] == 2


def test_rotor_critical_speed_with_damping_alone_stays_a_dp():
    # delta D enters L only through lam D: at lam = 0 nothing splits the DP (brute force: a 2-d null space)
    fam = rotor6.family()
    s = np.linalg.svd(fam.matrix(0.0, fam.resolve({"Omega": 1.0, "delta": 0.1})), compute_uv=False)
    assert s[-2] <= 1e-12 * s[0]
    res = pf.find_eps(
        fam, ("Omega", "kappa"), {"delta": 0.1}, {"Omega": (0.9, 1.1), "frequency": (-0.5, 0.5)}, progress=False
    )
    (dp,) = res.diabolical_points
    assert dp.kind == "real" and dp.status == "no_ep_predicted" and not dp.eps
    assert "does not split" in dp.note and res.status == "ok"


@pytest.mark.parametrize("a, b", [(0.05, 0.0), (0.05, 0.1), (0.05, -0.1)])
def test_real_dp_closed_form_circle(a, b):
    fam = real_family()
    res = pf.find_eps(fam, ("x", "y"), {"a": a, "b": b}, {"x": (-0.5, 0.5), "frequency": (-0.5, 0.5)}, progress=False)
    (dp,) = res.diabolical_points
    assert (
        dp.kind == "real" and dp.status == "ok" and abs(dp.params["x"]) <= 1e-12 and dp.eigenvalue == pytest.approx(0)
    )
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
    res = pf.find_eps(
        fam, ("x", "y"), {"c1": c1, "c2": c2}, {"x": (-0.5, 0.5), "frequency": (w0 - 0.5, w0 + 0.5)}, progress=False
    )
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
    res = pf.find_eps(
        fam, ("Omega", "kappa"), {"delta": t, "nu": 2 * t}, {"Omega": span, "frequency": (1.0, 2.0)}, progress=False
    )
    (dp,) = res.diabolical_points
    assert abs(dp.params["Omega"] - Omega0) <= 1e-9 and abs(dp.eigenvalue - 1j * omega0) <= 1e-9
    assert dp.status == "ok" and len(dp.eps) == 2
    for ep, (O, k) in zip(
        sorted(dp.eps, key=lambda e: e.params["Omega"]), sorted(rotor6.exceptional_points(b1, b2, t, 2 * t))
    ):
        assert abs(ep.params["Omega"] - O) + abs(ep.params["kappa"] - k) <= 50 * t**2


def test_doublets_at_rest_on_the_window_edge():
    fam = rotor6.family()
    t = 0.002
    res = pf.find_eps(
        fam,
        ("Omega", "kappa"),
        {"delta": t, "nu": 2 * t},
        {"Omega": (0.0, 0.1), "frequency": (0.5, 7.0)},
        progress=False,
    )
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
    res = pf.find_eps(
        fam,
        ("Omega", "kappa"),
        {"delta": 1e6, "nu": 0.2},
        {"Omega": (0.0, 2.5), "frequency": (0.0, 10.0)},
        progress=False,
    )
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


# ------------------------------------------------------------------------------ the shaft (e1) at its critical speeds
SHAFT_WINDOW = {"Omega": (-3.0, 3.0), "frequency": (0.0, 5.0)}


def shaft_polynomial(Omega, kappa=0.0, mu1=0.0, mu2=0.0, beta=0.0):
    a = 4.0 - Omega * Omega
    return np.polyadd(np.polymul([1, mu1, a], [1, mu2, a + kappa]), np.polymul([2 * Omega, -beta], [2 * Omega, -beta]))


def shaft_real_count(Omega, **fixed):
    r = np.roots(shaft_polynomial(Omega, **fixed))
    return int(np.sum(np.abs(r.imag) <= 1e-7))


def shaft_real_eps_on_base_line(center, **fixed):
    """Brute force: where the number of real roots changes on kappa = 0 near Omega = center (bisection)."""
    grid = np.linspace(center - 0.1, center + 0.1, 2001)
    counts = [shaft_real_count(w, **fixed) for w in grid]
    out = []
    for i in range(len(grid) - 1):
        if counts[i] != counts[i + 1]:
            lo, hi = grid[i], grid[i + 1]
            while hi - lo > 1e-12:
                mid = (lo + hi) / 2
                lo, hi = (mid, hi) if shaft_real_count(mid, **fixed) == counts[i] else (lo, mid)
            out.append((lo + hi) / 2)
    return out


def shaft_dp(sign, mu1=0.0, mu2=0.0, beta=0.0):
    """The closed-form DP (L = 0) of the perturbed shaft near Omega = 2 sign: (Omega, kappa, lambda)."""
    Omega = 2.0 * sign
    for _ in range(100):
        lam = beta / (2 * Omega)
        Omega = sign * np.sqrt(4 + lam * lam + mu1 * lam)
    return Omega, lam * (mu1 - mu2), beta / (2 * Omega)


@pytest.mark.parametrize("beta", [0.2, 0.05])
def test_shaft_circulatory_force_moves_the_critical_speed_dp_along_the_base_line(beta):
    from problems import shaft

    fam = shaft.family()
    fixed = {"mu1": 0.0, "mu2": 0.0, "beta": beta}
    res = pf.find_eps(fam, ("Omega", "kappa"), fixed, SHAFT_WINDOW, progress=False)
    real = [dp for dp in res.diabolical_points if dp.kind == "real"]
    assert sorted(round(dp.params["Omega"]) for dp in real) == [-2, 2] and res.status == "ok"
    for dp in real:
        sign = np.sign(dp.params["Omega"])
        assert abs(dp.eigenvalue) <= 1e-12 and dp.status == "no_ep_predicted" and not dp.eps, dp.note
        assert "does not split" in dp.note and "on the base line" in dp.note
        # first order: beta only shifts the double eigenvalue, by beta / 4 sign (derived: Q = -4 sign J, R_beta = J)
        shifted = dp.unfolding.eigenvalues({"beta": beta})
        assert np.allclose(shifted, sign * beta / 4, atol=1e-12)
        # the DP of the perturbed family, against the closed form (L = 0 exactly there)
        Omega_d, kappa_d, lam_d = shaft_dp(sign, beta=beta)
        got = dp.perturbed_dp
        assert abs(got["Omega"] - Omega_d) <= 1e-9 and abs(got["kappa"]) <= 1e-9 and abs(got["lambda"] - lam_d) <= 1e-9
        assert np.abs(fam.matrix(lam_d, fam.resolve({**fixed, "Omega": Omega_d}))).max() <= 1e-12
        # brute force on the base line: no real eigenvalue at all near it (a sum of two squares), so no real EP
        assert all(shaft_real_count(w, **fixed) == 0 for w in np.linspace(sign * 2 - 0.1, sign * 2 + 0.1, 401))
    # the EPs at rest (cf3): kappa = +-2 beta from the doublet 2i
    assert sorted(ep.params["kappa"] for ep in res) == pytest.approx([-2 * beta, 2 * beta], abs=1e-9)


def test_shaft_with_damping_real_eps_on_the_base_line_brute_force():
    from problems import shaft
    from problems.paper import MODELS

    fam, fixed = shaft.family(), dict(MODELS["shaft"]["fixed"])
    res = pf.find_eps(fam, ("Omega", "kappa"), fixed, SHAFT_WINDOW, progress=False)
    real = [dp for dp in res.diabolical_points if dp.kind == "real"]
    assert len(real) == 2 and res.status == "ok"
    for dp in real:
        sign = np.sign(dp.params["Omega"])
        expected = shaft_real_eps_on_base_line(2 * sign, **fixed)
        assert len(expected) == 2 and dp.status == "ok"
        got = sorted(ep.params["Omega"] for ep in dp.eps)
        assert len(got) == 2 and np.allclose(got, expected, atol=1e-6), (got, expected)
        for ep in dp.eps:
            assert ep.params["kappa"] == 0 and ep.eigenvalue.imag == 0
            p = shaft_polynomial(ep.params["Omega"], **fixed)  # a real double root of the closed form
            scale = np.abs(p).max()
            assert abs(np.polyval(p, ep.eigenvalue.real)) <= 1e-10 * scale
            assert abs(np.polyval(np.polyder(p), ep.eigenvalue.real)) <= 1e-8 * scale
        # damping moves the perturbed DP off the base line, to kappa = lambda (mu1 - mu2)
        Omega_d, kappa_d, lam_d = shaft_dp(sign, **fixed)
        got_dp = dp.perturbed_dp
        assert got_dp is not None and abs(kappa_d) > 1e-3
        assert abs(got_dp["Omega"] - Omega_d) <= 1e-9 and abs(got_dp["kappa"] - kappa_d) <= 1e-9
        assert abs(got_dp["lambda"] - lam_d) <= 1e-9
