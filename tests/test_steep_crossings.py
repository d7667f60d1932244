"""Crossings on the flanks of a decay rate that swings between two output values, against closed forms.

The sparse diagonal family ``L(lam) = lam I - diag(lam_k(Omega))`` has the eigenvalues ``lam_k`` themselves: one
whose decay rate peaks like a Lorentzian about as wide as the output spacing, and flat ones at levels it crosses
on both flanks, several crossings in one output interval. The crossing search sees the peak only through its
own evaluations (shared between the pairs of an interval); the references are the roots of the closed forms,
and the tolerance the search's own: its noise level ``1e-12`` of the eigenvalues' scale over the slope of the
difference (the eigenvalues themselves are exact to rounding here).
"""

import numpy as np
import pytest
import scipy.optimize as so
import scipy.sparse as sp

import pathfollow as pf

PEAK, WIDTH = 0.2037, 0.006  # the peak between two output values, about as wide as their spacing (0.01)
LEVELS = (-0.004, -0.006, -0.008, -0.009)  # (each crossed on both flanks between output values that see it)
SCALE = 5.05  # the largest tracked |lam| (at Omega = 0.5)


def decay_rates(Omega):
    steep = -0.01 + 0.0095 * WIDTH**2 / ((Omega - PEAK) ** 2 + WIDTH**2)
    return np.array([steep, *(level + 0.001 * Omega for level in LEVELS)])


def eigenvalues(Omega):
    """The five tracked (frequencies 1 to 5), then 35 far above them."""
    tracked = decay_rates(Omega) + 1j * (1.0 + np.arange(5) + 0.1 * Omega)
    return np.concatenate([tracked, -0.05 + 1j * (20.0 + np.arange(35))])


def steep_family():
    return pf.PolynomialFamily(
        [lambda Omega=0.0: sp.diags(-eigenvalues(Omega), format="csr"), sp.identity(40, format="csr")]
    )


def expected():
    """``(Omega, tolerance)`` of the eight crossings, ascending: the roots of the closed forms, and the search's
    tolerance there (``1e-13`` plus twice its noise level over the difference's slope)."""
    out = []
    for k in range(1, 5):
        g = lambda q, k=k: decay_rates(q)[0] - decay_rates(q)[k]
        for lo, hi in ((0.0, PEAK), (PEAK, 0.5)):
            root = so.brentq(g, lo, hi, xtol=1e-15)
            slope = (g(root + 1e-7) - g(root - 1e-7)) / 2e-7
            out.append((root, 1e-13 + 2e-12 * SCALE / abs(slope)))
    return sorted(out)


def located(cd, reference):
    found = sorted(cd.crossings, key=lambda c: c.p)
    assert [c.kind for c in found] == ["decay_rate"] * len(reference)
    for c, (root, tol) in zip(found, reference):
        assert abs(c.p - root) <= tol, (c.p, root, tol)
    return found


@pytest.mark.parametrize("span", [(0.0, 0.5), (0.5, 0.0)])
def test_every_crossing_on_the_flanks_is_located_to_the_search_tolerance(span):
    cd = pf.campbell(steep_family(), "Omega", span, p_eval=np.linspace(*span, 51), k=5, shift=3j, method="track")
    assert cd.status == "completed"
    for c in located(cd, expected()):  # the steep branch with each flat one; the eigenvalue recorded is the pair's
        i, j = (int(np.argmin(np.abs(eigenvalues(span[0]) - cd.branches[k].eigenvalue[0]))) for k in c.branches)
        assert 0 in (i, j)
        assert abs(c.eigenvalue - (eigenvalues(c.p)[i] + eigenvalues(c.p)[j]) / 2) <= 1e-10
