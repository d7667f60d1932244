"""Units are the user's: Bratu's problem in other units of F and x follows the same branch.

Independent references: the unscaled run (a change of units is exact in real arithmetic, so the
special points must agree to the location accuracy, not to the last digit) and the analytic fold
of the continuous problem, ``problems.bratu.FOLD_1D``, which the discrete fold approaches as
``O(h^2)``.
"""

from __future__ import annotations

import numpy as np
import pytest

import pathfollow as pf
from problems.bratu import FOLD_1D, bratu

N = 200
H2 = 1.0 / (N + 1) ** 2


def _run(f_scale: float, x_scale: float, n: int = N):
    """The Bratu branch of ``G(y, p) = f_scale * F(y / x_scale, p)`` to ``max u = 6``."""
    problem = bratu(n)
    F = lambda y, p: f_scale * problem.F(y / x_scale, p)

    def jac(y, p):
        Fx, Fp = problem.jac(y / x_scale, p)
        return (f_scale / x_scale) * Fx, f_scale * Fp

    u_max = pf.Event(lambda y, p: np.max(y) / x_scale - 6.0, name="u_max", terminal=True)
    # the arclength norm measured in the unscaled units, so that the steps are the same
    theta = 0.5
    weights = np.r_[np.full(n, 2 * theta / n / x_scale**2), 2 * (1 - theta)]
    run = pf.Continuation(
        F,
        problem.x0,
        0.0,
        (0.0, 4.0),
        jac=jac,
        events=[u_max],
        ds=0.1,
        ds_max=0.5,
        progress=False,
        weights=weights if x_scale != 1 else None,
    )
    return run.run()


@pytest.fixture(scope="module")
def reference():
    return _run(1.0, 1.0)


@pytest.mark.parametrize("f_scale, x_scale", [(1e6, 1.0), (1e-6, 1.0), (1e6, 1e3), (1e-3, 1e-3)])
def test_scaled_units_give_the_same_branch(reference, f_scale, x_scale):
    br = _run(f_scale, x_scale)
    assert br.status == reference.status == "stopped"
    kinds = lambda b: sorted(q.kind for q in b.special_points)
    assert kinds(br) == kinds(reference) == ["fold", "u_max"]
    fold, fold_ref = br.points("fold")[0], reference.points("fold")[0]
    assert abs(fold.p - fold_ref.p) <= 1e-8
    assert abs(fold.p - FOLD_1D) <= 3 * H2  # the discretisation error, O(h^2) with constant ~1.8
    assert np.max(np.abs(fold.x / x_scale - fold_ref.x)) <= 1e-6
    assert abs(br.points("u_max")[0].p - reference.points("u_max")[0].p) <= 1e-8


def test_a_fine_mesh_converges_at_its_rounding_floor():
    # on 2000 nodes |F| cannot drop below ~eps * 4 (n + 1)^2 * |u| ~ 1e-8 > newton_tol = 1e-10
    br = _run(1.0, 1.0, n=2000)
    assert br.status == "stopped", br.message
    fold = br.points("fold")[0]
    assert abs(fold.p - FOLD_1D) <= 3 / 2001**2
