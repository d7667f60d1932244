"""Fold and Hopf curves in two parameters and their codimension-two points.

References the code does not produce:

* normal forms whose curves and codimension-two points are known exactly: the cusp
  ``x' = p + q x - x^3`` (fold curve ``p^2 = 4 (q / 3)^3``, cusp at 0 with ``c = -1``), Bogdanov-Takens
  ``x' = y, y' = p + q x + x^2 - x y`` (fold curve ``p = q^2 / 4``, Hopf curve ``p = 0, q < 0`` with
  ``omega^2 = -q``, ``(a, b) = (1, -1)``), Bautin ``z' = (p + i) z + q z |z|^2 - z |z|^4`` (Hopf curve
  ``p = 0``, ``l1 = 2 q`` by hand, see ``test_hopf.py``, Bautin point at ``q = 0``), a zero-Hopf
  model (fold curve ``p = 0``, Hopf curve ``p = -(q / theta)^2``, meeting at 0) and two uncoupled
  oscillators (Hopf curve ``p = 0`` meeting the other's at ``q = 0``: a double Hopf point);
* the catalytic oscillator of the MatCont manual ("Example: a catalytic oscillator", MatCont 7p2
  Help/node70.html and node76.html; the same model in PyDSTool's PyCont docs): its cusp, two
  Bogdanov-Takens and two generalised-Hopf (Bautin) points as published there to 6 digits, and to
  1e-8 as solved independently at 40 digits (mpmath, exact symbolic derivatives: the defining
  systems F = 0, det J = 0 and a = 0 / the sum of principal 2x2 minors = 0 / c1 c2 = c3 with l1 = 0);
* normal-form coefficients on the normal forms themselves, worked by hand for unit eigenvectors
  ``(1, -i)/sqrt 2`` (``|x|^2 = 2 |z|^2`` in Cartesian coordinates): Bautin ``l2 = 4 s``, also after a
  rotation and the near-identity change ``x2 -> x2 + a x1^2``; zero-Hopf ``b, c, d``; double Hopf
  ``p_jk = 2 s_jk``; and MatCont's printed ``omega l2`` at the catalytic oscillator's GH points;
* the sparse Brusselator reaction-diffusion grid: its Hopf curve in ``(B, A)`` is
  ``B = 1 + A^2 - (d1 + d2) mu_1`` exactly (``problems/brusselator.py``).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st

import pathfollow as pf
from problems import brusselator


def test_cusp_normal_form():
    F = lambda x, p, q: [p + q * x[0] - x[0] ** 3, -x[1] + x[0] ** 2]
    br = pf.continuation(lambda x, p: F(x, p, 1.0), [-1.2, 1.44], -0.5, (-2, 2), ds=0.05)
    fc = pf.track_fold(F, br.points("fold")[0], (-1, 2), q0=1.0, ds=0.02, direction=-1)
    assert fc.status == "completed" and np.max(np.abs(fc.p**2 - 4 * (fc.q / 3) ** 3)) <= 1e-12
    (cusp,) = fc.points("cusp")
    assert abs(cusp.p) <= 1e-8 and abs(cusp.q) <= 1e-8 and abs(cusp.data["c"] + 1) <= 1e-8


def test_sparse_fold_curve_makes_one_lu_per_newton_step():
    """The cusp's fold curve ``p^2 = 4 (q / 3)^3`` with 199 more unknowns slaved to ``x_0`` (``F_x`` sparse, lower
    bidiagonal, eigenvalues ``q - 3 x_0^2, -1, ..., -199``): the engine's Jacobian is solved with the LU of ``M``
    made for the residual (Woodbury), so a Newton step factors nothing else and the curve is unchanged."""
    n = 200

    def F(x, p, q):
        return [p + q * x[0] - x[0] ** 3] + [0.5 * x[i - 1] ** 2 - i * x[i] for i in range(1, n)]

    x = np.zeros(n)
    x[0] = -1.2
    for i in range(1, n):
        x[i] = 0.5 * x[i - 1] ** 2 / i
    br = pf.continuation(lambda x, p: F(x, p, 1.0), x, -0.528, (-2, 2), ds=0.05)
    assert br.stats["jacobian"] == "casadi" and sp.issparse(pf.System(lambda x, p: F(x, p, 1.0), n).jacobian(x, 0)[0])
    fc = pf.track_fold(F, br.points("fold")[0], (0.5, 2), q0=1.0, ds=0.05)
    assert fc.status == "completed" and len(fc) > 5 and np.max(np.abs(fc.p**2 - 4 * (fc.q / 3) ** 3)) <= 1e-12
    stats = fc.branch.stats
    assert stats["factorizations_jacobian"] == 1  # the start's tangent (its rcond test needs the assembled matrix)
    assert stats["factorizations_bordered"] <= stats["residuals"]  # (one per Newton step and one per Newton call)


def _bt(x, p, q):
    return [x[1], p + q * x[0] + x[0] ** 2 - x[0] * x[1]]


def test_bogdanov_takens_normal_form_and_the_switch_to_its_hopf_curve():
    br = pf.continuation(lambda x, p: _bt(x, p, 1.0), [-1.0, 0], 0.0, (-1, 1), ds=0.05)
    fc = pf.track_fold(_bt, br.points("fold")[0], (-1, 1.5), q0=1.0, ds=0.05, direction=-1)
    assert np.max(np.abs(fc.p - fc.q**2 / 4)) <= 1e-12
    (bt,) = fc.points("bogdanov_takens")
    assert abs(bt.p) <= 1e-8 and abs(bt.q) <= 1e-8
    assert abs(bt.data["a"] - 1) <= 1e-8 and abs(bt.data["b"] + 1) <= 1e-8
    hc = pf.track_hopf(_bt, bt, (-1, 0.5), ds=0.02)  # one call: the Hopf curve that starts there
    assert hc.success and hc.q.max() < 0 and hc.q.min() == -1
    assert np.max(np.abs(hc.p)) <= 1e-12 and np.max(np.abs(hc.omega**2 + hc.q)) <= 1e-10


def test_bautin_normal_form():
    def F(x, p, q):
        r2 = x[0] ** 2 + x[1] ** 2
        return [p * x[0] - x[1] + q * x[0] * r2 - x[0] * r2**2, x[0] + p * x[1] + q * x[1] * r2 - x[1] * r2**2]

    br = pf.continuation(lambda x, p: F(x, p, -0.5), [0, 0], -0.3, (-0.3, 0.3), stability=True, ds=0.05)
    hc = pf.track_hopf(F, br.points("hopf")[0], (-1, 1), q0=-0.5, ds=0.05)
    assert np.max(np.abs(hc.p)) <= 1e-12 and np.max(np.abs(hc.omega - 1)) <= 1e-12
    (gh,) = hc.points("bautin")
    assert abs(gh.q) <= 1e-8 and abs(gh.data["frequency"] - 1) <= 1e-8


def test_zero_hopf_on_both_curves():
    theta, omega = 1.5, 2.0

    def F(x, p, q):
        u, y1, y2 = x[0], x[1], x[2]
        return [
            p + u**2 + 0.7 * (y1**2 + y2**2),
            (q + theta * u) * y1 - omega * y2,
            omega * y1 + (q + theta * u) * y2 - y1**2 * y2,
        ]

    br = pf.continuation(lambda x, p: F(x, p, -1.0), [-1.0, 0, 0], -1.0, (-2, 1), ds=0.05, stability=True)
    fc = pf.track_fold(F, br.points("fold")[0], (-1, 1), q0=-1.0, ds=0.05)
    (zh,) = fc.points("zero_hopf")
    assert abs(zh.p) <= 1e-8 and abs(zh.q) <= 1e-8 and abs(zh.data["frequency"] - omega) <= 1e-8
    # w0' = b w0^2 + c |w1|^2, w1' = (i omega + d w0) w1 with |y|^2 = 2 |w1|^2 (<q1, q1> = 1): b = 1, c = 1.4, d = theta
    assert np.allclose([zh.data[k] for k in ("b", "c", "d_real", "theta")], [1, 1.4, theta, theta], atol=1e-9)
    hc = pf.track_hopf(F, br.points("hopf")[0], (-1, 1), q0=-1.0, ds=0.05)
    assert np.max(np.abs(hc.p + (hc.q / theta) ** 2)) <= 1e-12
    assert [c.kind for c in hc.special_points] == ["zero_hopf"]  # (l1 has a pole there, not a zero)
    assert abs(hc.points("zero_hopf")[0].q) <= 1e-8


def test_double_hopf():
    w2 = np.sqrt(2.0)

    def F(x, p, q):
        r1, r2 = x[0] ** 2 + x[1] ** 2, x[2] ** 2 + x[3] ** 2
        return [
            p * x[0] - x[1] - r1 * x[0] + x[2] ** 2,
            x[0] + p * x[1] - r1 * x[1],
            q * x[2] - w2 * x[3] - r2 * x[2],
            w2 * x[2] + q * x[3] - r2 * x[3] + x[0] * x[1],
        ]

    br = pf.continuation(lambda x, p: F(x, p, -0.5), [0, 0, 0, 0], -0.5, (-0.5, 0.5), ds=0.05, stability=True)
    hc = pf.track_hopf(F, br.points("hopf")[0], (-1, 1), q0=-0.5, ds=0.05)
    (dh,) = hc.points("double_hopf")
    assert abs(dh.q) <= 1e-8 and abs(dh.data["frequency_1"] - 1) <= 1e-8 and abs(dh.data["frequency_2"] - w2) <= 1e-8


def test_double_hopf_coefficients_of_the_normal_form():
    """z_k' = (m_k + i w_k) z_k + (s_k1 |z_1|^2 + s_k2 |z_2|^2) z_k in Cartesian coordinates: with unit eigenvectors
    (1, -i)/sqrt 2, |x_k|^2 = 2 |z_k|^2, so p_jk = 2 s_jk."""
    w2, (s11, s12, s21, s22) = np.sqrt(2.0), (-1.0, 0.5, -0.3, -2.0)

    def F(x, p, q):
        r1, r2 = x[0] ** 2 + x[1] ** 2, x[2] ** 2 + x[3] ** 2
        a, b = s11 * r1 + s12 * r2, s21 * r1 + s22 * r2
        return [
            p * x[0] - x[1] + a * x[0],
            x[0] + p * x[1] + a * x[1],
            q * x[2] - w2 * x[3] + b * x[2],
            w2 * x[2] + q * x[3] + b * x[3],
        ]

    br = pf.continuation(lambda x, p: F(x, p, -0.5), [0, 0, 0, 0], -0.5, (-0.5, 0.5), ds=0.05, stability=True)
    (dh,) = pf.track_hopf(F, br.points("hopf")[0], (-1, 1), q0=-0.5, ds=0.05).points("double_hopf")
    assert np.allclose(
        [dh.data[k] for k in ("p11", "p12", "p21", "p22")], [2 * s11, 2 * s12, 2 * s21, 2 * s22], atol=1e-9
    )


@settings(max_examples=6, deadline=None)
@given(a=st.floats(-1.5, 1.5), angle=st.floats(0, 3.1), s=st.floats(-2, 2).filter(lambda v: abs(v) > 0.1))
def test_second_lyapunov_coefficient_is_the_normal_forms(a, angle, s):
    """The Bautin normal form z' = (p + i) z + q z |z|^2 + s z |z|^4, rotated and changed by x2 -> x2 + a x1^2 (which
    leaves l2 alone but fills every derivative up to the fifth): in Cartesian coordinates |x|^2 = 2 |z|^2 with unit
    eigenvectors, so c2 = 4 s and l2 = Re c2 / omega = 4 s at the Bautin point q = 0."""
    c, si = np.cos(angle), np.sin(angle)

    def F(z, p, q):
        y1, y2 = z[0], z[1] + a * z[0] ** 2
        x1, x2 = c * y1 - si * y2, si * y1 + c * y2
        r2 = x1**2 + x2**2
        f1 = p * x1 - x2 + q * x1 * r2 + s * x1 * r2**2
        f2 = x1 + p * x2 + q * x2 * r2 + s * x2 * r2**2
        g1, g2 = c * f1 + si * f2, -si * f1 + c * f2
        return [g1, g2 - 2 * a * z[0] * g1]

    br = pf.continuation(lambda x, p: F(x, p, -0.5), [0, 0], -0.3, (-0.3, 0.3), stability=True, ds=0.05)
    (gh,) = pf.track_hopf(F, br.points("hopf")[0], (-1, 1), q0=-0.5, ds=0.05).points("bautin")
    assert abs(gh.q) <= 1e-8 and abs(gh.data["l2"] - 4 * s) <= 1e-7 * max(1.0, abs(s))


Q1, Q3, Q4, Q5, Q6 = 2.5, 10.0, 0.0675, 1.0, 0.1


def catalytic(X, q2, k):
    x, y, s = X[0], X[1], X[2]
    z = 1 - x - y - s
    return [2 * Q1 * z**2 - 2 * Q5 * x**2 - Q3 * x * y, q2 * z - Q6 * y - Q3 * x * y, Q4 * (z - k * s)]


@pytest.fixture(scope="module")
def catalytic_branch():
    x0 = [0.0163575430401565, 0.523971184590407, 0.328336623121026]
    return pf.continuation(
        lambda X, q2: catalytic(X, q2, 0.4),
        x0,
        1.0515,
        (0.9, 1.2),
        stability=True,
        ds=0.001,
        ds_max=0.005,
        direction=-1,
        max_steps=3000,
    )


def test_catalytic_oscillator_equilibria_match_matcont(catalytic_branch):
    kinds = {q.kind: q for q in catalytic_branch.special_points}
    folds = sorted(q.p for q in catalytic_branch.points("fold"))
    assert np.allclose(folds, [1.04204850537853, 1.05220028786995], atol=1e-9)
    h2 = catalytic_branch.points("hopf")[0]
    assert abs(h2.p - 1.04099156953262) <= 1e-9 and abs(h2.frequency - 0.0591061479357754) <= 1e-9
    # MatCont prints omega * l1 = 4.332247 at its (rounded) point; the 40-digit value is 4.33137897821287
    assert abs(h2.frequency * h2.lyapunov - 4.33137897821287) <= 1e-6 and "hopf" in kinds


def test_catalytic_oscillator_codimension_two_points(catalytic_branch):
    fold = catalytic_branch.points("fold")[-1]
    curves = [
        pf.track_fold(catalytic, fold, (0.0, 2.0), q0=0.4, ds=0.005, ds_max=0.02, max_steps=2000, direction=d)
        for d in (1, -1)
    ]
    found = [c for fc in curves for c in fc.special_points]
    (cp,) = [c for c in found if c.kind == "cusp"]
    assert abs(cp.p - 1.00640832967832) <= 1e-8 and abs(cp.q - 0.355991273208677) <= 1e-8
    assert abs(cp.data["c"] - 0.362788656889451) <= 1e-8  # MatCont: 0.3627908
    bts = sorted((c for c in found if c.kind == "bogdanov_takens"), key=lambda c: c.p)
    published = [
        (1.16119870882174, 0.722339072522229, 0.0482256452, 1.9376325696),
        (1.41762763760065, 0.971397573485313, 0.0837844414, 2.1362799251),
    ]  # MatCont: a, b up to sign
    assert len(bts) == 2
    for c, (p, q, a, b) in zip(bts, published):
        assert abs(c.p - p) <= 1e-8 and abs(c.q - q) <= 1e-8
        assert abs(c.data["a"] - a) <= 1e-8 and abs(c.data["b"] - b) <= 1e-8
    x0 = [0.0163575430401565, 0.523971184590407, 0.328336623121026]
    (hopf,) = pf.continuation(
        lambda X, q2: catalytic(X, q2, 0.4), x0, 1.0515, (1.0515, 1.06), stability=True, ds=0.001, ds_max=0.005
    ).points("hopf")  # H1 of the manual
    assert abs(hopf.p - 1.05155746245773) <= 1e-9
    hc = pf.track_hopf(catalytic, hopf, (0.0, 2.0), q0=0.4, ds=0.005, ds_max=0.02, max_steps=2000, direction=-1)
    gh = sorted(hc.points("bautin"), key=lambda c: c.p)
    assert len(gh) == 2
    for c, (p, q, w2) in zip(
        gh,
        [
            (0.891318980774319, 0.232487354203037, 0.0033241496642681),
            (0.924255015218579, 0.305879267477929, 0.00351230600903791),
        ],
    ):
        assert abs(c.p - p) <= 1e-8 and abs(c.q - q) <= 1e-8 and abs(c.data["frequency"] ** 2 - w2) <= 1e-9
    # MatCont prints omega * l2: -776.8956 and -240.1240 at its (tolerance-located) points
    for c, published in zip(gh, (-776.8956, -240.1240)):
        assert abs(c.data["frequency"] * c.data["l2"] - published) <= 1e-4 * abs(published)
    (bt,) = hc.points("bogdanov_takens")  # the curve ends there (status "stopped"), at a BT point of the fold curve
    assert hc.status == "stopped" and min(abs(bt.p - c.p) + abs(bt.q - c.q) for c in bts) <= 1e-8


def test_sparse_hopf_curve_of_the_reaction_diffusion_grid(tmp_path):
    N = 200
    F = brusselator.reaction_diffusion(N)
    br = pf.continuation(F, np.tile([1.0, 2.0], N), 2.0, (2.0, 2.3), stability=True, ds=0.1, ds_max=0.2)
    hc = pf.track_hopf(F, br.points("hopf")[0], (0.8, 1.3), q0=1.0, ds=0.05, ds_max=0.1)
    assert hc.status == "completed" and len(hc) > 5
    # no codimension-two point: on the curve mode j >= 2 has the trace (d1 + d2)(mu_j - mu_1) < 0 and every
    # mode a positive determinant (the bialternate sign over the computed eigenvalues found a double Hopf point)
    assert hc.special_points == []
    reference = [brusselator.hopf_reaction_diffusion(N, A) for A in hc.q]
    assert np.max(np.abs(hc.p - [r[0] for r in reference])) <= 1e-9
    assert np.max(np.abs(hc.omega - [r[1] for r in reference])) <= 1e-9
    # one LU per Newton step: that of M, made for the residual; the Jacobian's solves are GMRES on an LU kept
    # from an earlier point (the start's tangent and a refresh every few points), no chord step
    stats = hc.branch.stats
    assert stats["factorizations_bordered"] <= stats["residuals"]  # (one per Newton step and one per Newton call)
    assert stats["factorizations_jacobian"] <= 1 + stats["steps"] / 2 and stats["gmres_iterations"] > 0
    hc.save(tmp_path / "h.npz")
    back = pf.BifurcationCurve.load(tmp_path / "h.npz")
    assert np.array_equal(back.p, hc.p) and np.array_equal(back.omega, hc.omega) and back.kind == "hopf"


def test_count_based_test_functions_keep_their_sign_on_partial_spectra():
    """What a sparse system computes is the few eigenvalues nearest its shifts; any such subset that keeps the
    unstable ones and those nearest the axis gives the same sign (the bialternate sign does not)."""
    full = np.array([0.3 + 2j, 0.3 - 2j, -0.02 + 1j, -0.02 - 1j, -0.5, -4.0, -7.0 + 3j, -7.0 - 3j, 0.1, -20.0])
    subsets = [full, full[:9], full[[0, 1, 2, 3, 4, 8]], full[[0, 1, 2, 3, 8, 9]]]  # (full[:9]: -20 dropped)
    for test, value in ((pf.stability.pair_crossing_test, -0.02), (pf.stability.real_crossing_test, -0.1)):
        assert {test(lam) for lam in subsets} == {value}
    bialternate = lambda lam: np.sign(np.prod([lam[i] + lam[j] for i in range(len(lam)) for j in range(i)]).real)
    assert len({bialternate(lam) for lam in subsets}) == 2
    # a real pair +-r (a neutral saddle) is no crossing
    assert pf.stability.pair_crossing_test(np.array([1.0, -1.0, -0.5 + 1j, -0.5 - 1j])) == 0.5


def test_curve_save_load_keeps_the_codimension_two_points(tmp_path):
    br = pf.continuation(lambda x, p: _bt(x, p, 1.0), [-1.0, 0], 0.0, (-1, 1), ds=0.05)
    fc = pf.track_fold(_bt, br.points("fold")[0], (-1, 1.5), q0=1.0, ds=0.05, direction=-1)
    fc.save(tmp_path / "f.json")
    back = pf.BifurcationCurve.load(tmp_path / "f.json")
    assert [c.kind for c in back.special_points] == ["bogdanov_takens"]
    assert back.special_points[0].data == fc.special_points[0].data and np.array_equal(back.q, fc.q)
    with pytest.raises(pf.InvalidInputError, match="known kinds"):
        back.points("bautin")


def test_bad_starts_are_refused():
    br = pf.continuation(lambda x, p: _bt(x, p, 1.0), [-1.0, 0], 0.0, (-1, 1), ds=0.05)
    with pytest.raises(pf.InvalidInputError, match="kind 'hopf'"):
        pf.track_hopf(_bt, br.points("fold")[0], (-1, 1), q0=1.0)
    with pytest.raises(pf.InvalidInputError, match="q0"):
        pf.track_fold(_bt, br.points("fold")[0], (-1, 1), q0="one")


def test_a_bracketed_hopf_point_is_refused_clearly():
    # mypy found it: a Hopf point whose location failed has no frequency, and track_hopf multiplied by None
    br = pf.continuation(lambda x, B: brusselator.ode(x, B, 1.0), [1.0, 1.0], 1.0, (1.0, 3.0), stability=True, ds=0.05)
    bracketed = dataclasses.replace(br.points("hopf")[0], status="bracketed", data={})
    with pytest.raises(pf.InvalidInputError, match="bracketed, without its frequency"):
        pf.track_hopf(brusselator.ode, bracketed, (0.5, 2.0), q0=1.0, ds=0.05)


def test_catalytic_hopf_curve_from_a_bt_point_and_to_one_with_large_steps(catalytic_branch):
    """From BT1 of the fold curve (one call) the Hopf curve runs through both GH points to BT2; followed with
    steps large enough to land on the system's omega = 0 solutions, it still ends at the BT point it meets."""
    fold = catalytic_branch.points("fold")[-1]
    fc = pf.track_fold(catalytic, fold, (0.0, 2.0), q0=0.4, ds=0.005, ds_max=0.02, max_steps=2000, direction=-1)
    bt1 = min(fc.points("bogdanov_takens"), key=lambda c: c.q)
    assert abs(bt1.q - 0.722339072522229) <= 1e-8
    hc = pf.track_hopf(catalytic, bt1, (0.0, 2.0), ds=0.005, ds_max=0.02, max_steps=2000)
    assert [c.kind for c in hc.special_points] == ["bautin", "bautin", "bogdanov_takens"]
    assert abs(hc.special_points[-1].q - 0.971397573485313) <= 1e-8 and hc.status == "stopped"
    x0 = [0.0163575430401565, 0.523971184590407, 0.328336623121026]
    (h1,) = pf.continuation(
        lambda X, q2: catalytic(X, q2, 0.4), x0, 1.0515, (1.0515, 1.06), stability=True, ds=0.001, ds_max=0.005
    ).points("hopf")
    to_bt1 = pf.track_hopf(catalytic, h1, (0.0, 2.0), q0=0.4, ds=0.005, ds_max=0.02, max_steps=2000)
    assert to_bt1.status == "stopped" and abs(to_bt1.points("bogdanov_takens")[0].q - bt1.q) <= 1e-8
