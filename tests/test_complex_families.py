"""A family with complex coefficients: the PT-symmetric gain/loss dimer ``L = lam I - A(k)``,
``A = [[i g, k], [k, -i g]]``, whose eigenvalues ``+-sqrt(k^2 - g^2)`` (closed form) are imaginary for
``k < g``, real beyond, and meet at the EP ``k = g, lam = 0`` (codimension one: PT symmetry).

Every method passes the EP by one convention (the branch leaves it in the direction
``i (lam_before - lam_EP)``: the one arriving from ``+i`` leaves along the negative real axis),
records it once, exactly, and reports the onset of instability there once.
"""

import numpy as np
import pytest

import pathfollow as pf

G = 0.7


def dimer():
    return pf.PolynomialFamily([lambda k: -np.array([[1j * G, k], [k, -1j * G]]), np.eye(2)])


def exact(k, upper: bool):
    """The branch that starts at ``+i g`` (``upper``) or ``-i g``, by the convention."""
    root = np.sqrt(np.asarray(k, dtype=complex) ** 2 - G**2)  # principal: i sqrt(g^2 - k^2) below the EP
    below = np.asarray(k) < G
    z = np.where(below, root, -root)  # past the EP the upper branch takes -sqrt(k^2 - g^2)
    return z if upper else -z


def grids():
    on = np.linspace(0.0, 2 * G, 41)
    on[20] = G  # the EP exactly at an output value
    return {"none": None, "on": on, "off": np.linspace(0.0, 2 * G, 36)}


@pytest.mark.parametrize("grid", ["none", "on", "off"])
@pytest.mark.parametrize("method", ["auto", "arclength", "track", "eig"])
def test_every_method_passes_the_ep_by_the_convention(method, grid):
    p_eval = grids()[grid]
    if method == "track" and p_eval is None:
        pytest.skip("track needs p_eval")
    cd = pf.campbell(dimer(), "k", (0.0, 2 * G), p_eval=p_eval, method=method)
    assert cd.status == "completed" and len(cd.branches) == 2
    (ep,) = cd.exceptional_points
    assert ep.success and sorted(ep.branches) == [0, 1]
    assert abs(ep.p - G) <= 1e-12 and abs(ep.eigenvalue) <= 1e-10
    for br in cd.branches:
        upper = br.eigenvalue[0].imag > 0
        away = np.abs(br.p - G) > 1e-6  # (next to the EP the eigenvalue is as sensitive as sqrt)
        assert np.max(np.abs(br.eigenvalue[away] - exact(br.p[away], upper))) <= 1e-8
    (event,) = cd.stability_events
    assert event.kind == "divergence" and event.direction == 1 and abs(event.p - G) <= 1e-12


@pytest.mark.parametrize("end", [G, G + 1e-7, G + 1e-3])
@pytest.mark.parametrize("method", ["arclength", "track", "eig"])
def test_an_ep_at_or_next_to_the_span_end_completes_the_branch(method, end):
    p_eval = np.linspace(0.0, end, 11)
    cd = pf.campbell(dimer(), "k", (0.0, end), p_eval=p_eval, method=method)
    assert cd.status == "completed"
    assert [abs(ep.p - G) <= 1e-12 for ep in cd.exceptional_points] == [True]
    for br in cd.branches:
        assert br.p[-1] == end
        assert abs(br.eigenvalue[-1] - exact(end, br.eigenvalue[0].imag > 0)) <= 1e-6
