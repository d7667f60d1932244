"""Stability along branches and Hopf points, against closed forms the code does not produce.

* Brusselator ODE: Hopf at ``B = 1 + A^2`` with frequency ``A`` (linear algebra of the 2x2 Jacobian).
* Its 1-D reaction-diffusion discretisation (sparse, 400 unknowns): ``B_H = 1 + A^2 - (d1 + d2) mu_1``
  from the discrete Laplacian's first eigenvalue (``problems/brusselator.py``).
* The Hopf normal form ``z' = (p + i) z + q z |z|^2`` in Cartesian coordinates: worked by hand with
  Kuznetsov's formula (``q = (1, -i)/sqrt 2``, ``<q, q> = 1``, ``C(q, q, conj q) = 4 q``, no quadratic
  terms) ``l1 = 2 q``; it is invariant under a rotation and under the near-identity change
  ``x2 -> x2 + a x1^2`` (which adds quadratic terms: the ``B`` parts of the formula must cancel them).
* A neutral saddle (eigenvalues ``1 + p`` and ``p - 1``: the bialternate product vanishes at ``p = 0``)
  is not a Hopf point.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pathfollow as pf
from problems import brusselator


@pytest.mark.parametrize("A", [1.0, 2.0])
def test_brusselator_hopf_at_closed_form(A):
    br = pf.continuation(
        lambda x, B: brusselator.ode(x, B, A), [A, 1.0 / A], 1.0, (1.0, 2 + A**2), stability=True, ds=0.05
    )
    (h,) = br.points("hopf")
    assert h.status == "located"
    assert abs(h.p - (1 + A**2)) <= 1e-10
    assert abs(h.frequency - A) <= 1e-10
    assert h.lyapunov < 0  # supercritical (a stable cycle is born)
    assert list(br.n_unstable[:2]) == [0, 0] and br.n_unstable[-1] == 2


def test_sparse_reaction_diffusion_hopf_points():
    N = 200
    F = brusselator.reaction_diffusion(N)
    br = pf.continuation(F, np.tile([1.0, 2.0], N), 2.0, (2.0, 2.6), stability=True, ds=0.1, ds_max=0.2)
    assert br.stats["jacobian"] == "casadi" and br.eigenvalues.shape[0] == len(br)
    hopf = br.points("hopf")
    B1, omega1 = brusselator.hopf_reaction_diffusion(N)
    assert abs(hopf[0].p - B1) <= 1e-10 and abs(hopf[0].frequency - omega1) <= 1e-10
    mu2 = brusselator.laplacian_eigenvalue(N, 2)
    assert abs(hopf[1].p - (2 - 0.012 * mu2)) <= 1e-10  # mode 2


def _normal_form(a=0.0, angle=0.0):
    """The Hopf normal form, rotated by ``angle`` and changed by ``x2 -> x2 + a x1^2``."""
    c, s = np.cos(angle), np.sin(angle)

    def F(z, p, q):
        # x = R phi(z): phi(z) = (z1, z2 + a z1^2); the field in z is D phi^{-1} R^T f(R phi(z))
        y1, y2 = z[0], z[1] + a * z[0] ** 2
        x1, x2 = c * y1 - s * y2, s * y1 + c * y2
        r2 = x1**2 + x2**2
        f1, f2 = p * x1 - x2 + q * x1 * r2, x1 + p * x2 + q * x2 * r2
        g1, g2 = c * f1 + s * f2, -s * f1 + c * f2
        return [g1, g2 - 2 * a * z[0] * g1]

    return F


@settings(max_examples=15, deadline=None)
@given(a=st.floats(-2, 2), angle=st.floats(0, 3.1), q=st.floats(-1, 1).filter(lambda v: abs(v) > 0.05))
def test_first_lyapunov_coefficient_is_the_normal_forms(a, angle, q):
    F = _normal_form(a, angle)
    br = pf.continuation(lambda x, p: F(x, p, q), [0.0, 0.0], -0.2, (-0.2, 0.2), stability=True, ds=0.05)
    (h,) = br.points("hopf")
    assert abs(h.p) <= 1e-12 and abs(h.frequency - 1) <= 1e-12
    assert abs(h.lyapunov - 2 * q) <= 1e-9 * max(1.0, abs(q))


def test_neutral_saddle_is_not_a_hopf_point():
    def F(x, p):
        return [(1 + p) * x[0] - x[0] ** 3 * 0, (p - 1) * x[1]]

    br = pf.continuation(F, [0.0, 0.0], -0.5, (-0.5, 0.5), stability=True, ds=0.05)
    assert br.points("hopf") == [] and br.status == "completed"


def test_hopf_points_survive_save_and_load(tmp_path):
    br = pf.continuation(lambda x, B: brusselator.ode(x, B), [1.0, 1.0], 1.0, (1.0, 3.0), stability=True, ds=0.05)
    for suffix in (".json", ".npz"):
        br.save(tmp_path / f"b{suffix}")
        back = pf.load_branch(tmp_path / f"b{suffix}")
        assert back == br and back.points("hopf")[0].lyapunov == br.points("hopf")[0].lyapunov
        assert np.array_equal(back.n_unstable, br.n_unstable)


def test_stop_at_hopf_needs_stability():
    with pytest.raises(pf.InvalidInputError, match="stability=True"):
        pf.continuation(lambda x, B: brusselator.ode(x, B), [1.0, 1.0], 1.0, (1.0, 3.0), stop_at="hopf")
    br = pf.continuation(
        lambda x, B: brusselator.ode(x, B), [1.0, 1.0], 1.0, (1.0, 3.0), stop_at="hopf", stability=True, ds=0.05
    )
    assert br.status == "stopped" and abs(br.p[-1] - 2) <= 1e-10


@pytest.mark.parametrize("A", [1.0, 2.0, 3.0])
def test_brusselator_first_lyapunov_coefficient(A):
    """``l1 = -(A^2 + 2) / (2 A (2 A^2 + 1))``: sympy from Kuznetsov's formula, and checked independently by
    the amplitude of the stable cycle at ``B = B_H + eps`` (shooting with solve_ivp, extrapolated to eps = 0:
    -0.4999999996 at A = 1, -0.1666666660 at A = 2), ``|z|^2 = -alpha / (omega l1)``."""
    br = pf.continuation(
        lambda x, B: brusselator.ode(x, B, A), [A, 1.0 / A], 1.0, (1.0, 2 + A**2), stability=True, ds=0.05
    )
    assert abs(br.points("hopf")[0].lyapunov + (A**2 + 2) / (2 * A * (2 * A**2 + 1))) <= 1e-10


def test_lorenz_hopf_is_subcritical():
    """Lorenz (s = 10, b = 8/3): Hopf at r = s (s + b + 3) / (s - b - 1) = 470/19, omega = 4 sqrt(2090) / 19,
    l1 = 6857916639 sqrt(2090) / 1180782168088325 (sympy; shooting the unstable cycle agrees to 6e-8)."""
    s, b = 10.0, 8.0 / 3.0

    def F(X, r):
        x, y, z = X[0], X[1], X[2]
        return [s * (y - x), r * x - y - x * z, x * y - b * z]

    r0 = 20.0
    e = np.sqrt(b * (r0 - 1))
    br = pf.continuation(F, [e, e, r0 - 1], r0, (r0, 30.0), stability=True, ds=0.5, ds_max=1.0)
    (h,) = br.points("hopf")
    assert abs(h.p - 470 / 19) <= 1e-10 and abs(h.frequency - 4 * np.sqrt(2090) / 19) <= 1e-10
    assert abs(h.lyapunov - 6857916639 * np.sqrt(2090) / 1180782168088325) <= 1e-12


def test_adaptive_control_example_of_matcont():
    """MatCont manual, "adaptive control" (Help/node62.html): x' = y, y' = z, z' = -a z - y - x + x^2 has a Hopf
    point at the origin for a = 1 with omega = 1 and the printed first Lyapunov coefficient -3.000001e-01
    (exactly -3/10)."""
    F = lambda X, a: [X[1], X[2], -a * X[2] - X[1] - X[0] + X[0] ** 2]
    br = pf.continuation(F, [0.0, 0.0, 0.0], 1.2, (0.8, 1.2), stability=True, direction=-1, ds=0.05)
    (h,) = br.points("hopf")
    assert abs(h.p - 1) <= 1e-12 and abs(h.frequency - 1) <= 1e-12 and abs(h.lyapunov + 0.3) <= 1e-10
