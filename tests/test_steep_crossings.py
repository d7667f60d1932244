"""Crossings on the flanks of a decay rate that swings between two output values, against closed forms.

The sparse diagonal family ``L(lam) = lam I - diag(lam_k(Omega))`` has the eigenvalues ``lam_k`` themselves: one
whose decay rate peaks like a Lorentzian narrower than the output spacing, and flat ones at levels it crosses
on both flanks, several crossings in one output interval. The crossing search sees the peak only through its
own evaluations (shared between the pairs of an interval); the references are the roots of the closed forms.
"""

import numpy as np
import pytest
import scipy.optimize as so
import scipy.sparse as sp

import pathfollow as pf

PEAK, WIDTH = 0.2037, 0.006  # the peak between two output values, about as wide as their spacing (0.01)
LEVELS = (-0.004, -0.006, -0.008, -0.009)  # (each crossed on both flanks between output values that see it)


def decay_rates(Omega):
    steep = -0.01 + 0.0095 * WIDTH**2 / ((Omega - PEAK) ** 2 + WIDTH**2)
    return np.array([steep, *(level + 0.001 * Omega for level in LEVELS)])


def eigenvalues(Omega):
    """The five tracked (frequencies 1 to 5), then 35 far above them."""
    tracked = decay_rates(Omega) + 1j * (1.0 + np.arange(5) + 0.1 * Omega)
    return np.concatenate([tracked, -0.05 + 1j * (20.0 + np.arange(35))])


@pytest.fixture(scope="module")
def diagram():
    fam = pf.PolynomialFamily(
        [lambda Omega=0.0: sp.diags(-eigenvalues(Omega), format="csr"), sp.identity(40, format="csr")]
    )
    cd = pf.campbell(fam, "Omega", (0.0, 0.5), p_eval=np.linspace(0.0, 0.5, 51), k=5, shift=3j, method="track")
    assert cd.status == "completed"
    return cd


def test_every_crossing_on_the_flanks_is_located_to_rounding(diagram):
    expected = []
    for k in range(1, 5):
        g = lambda q, k=k: decay_rates(q)[0] - decay_rates(q)[k]
        expected += [so.brentq(g, lo, hi, xtol=1e-15) for lo, hi in ((0.0, PEAK), (PEAK, 0.5))]
    found = sorted(diagram.crossings, key=lambda c: c.p)
    assert [c.kind for c in found] == ["decay_rate"] * 8
    assert all(0 in c.branches for c in found)
    assert np.max(np.abs(np.array([c.p for c in found]) - np.sort(expected))) <= 1e-11
    for c in found:  # the eigenvalue recorded is the pair's at the crossing
        lams = eigenvalues(c.p)
        assert abs(c.eigenvalue - (lams[c.branches[0]] + lams[c.branches[1]]) / 2) <= 1e-11
