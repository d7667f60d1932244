"""The exact string above its critical speed (``Omega > 1``, eqs. s4-s5), against its closed-form lines.

There the lines ``i n (1 + Omega)`` of the forward waves are crossed by the steep lines ``i m (1 - Omega)``
(``m < 0``, slope ``-m``), exactly at ``n (1 + Omega) = -m (Omega - 1)``: at ``Omega = 1.01``, with ``m = -201 n``.
A diagram started there starts on those DPs: each splits into two branches, along the slopes ``n`` and ``201 n`` of
its degenerate perturbation problem. Started beside them (as Fig. 5(a) is), only the forward lines are followed.
"""

import numpy as np
import pytest

import pathfollow as pf
from pathfollow.eigenbranch import degenerate_slopes
from problems import string


def on_lines(br) -> bool:
    """Whether the branch lies on one line ``i n (1 + Omega)`` or ``i m (1 - Omega)`` (integer n, m) to 1e-10."""
    for sign in (1, -1):
        n = br.eigenvalue.imag / (1 + sign * br.p)
        if (
            np.all(np.abs(n - np.round(n[0])) <= 1e-10 * max(1, abs(n[0])))
            and np.max(np.abs(br.eigenvalue.real)) < 1e-10
        ):
            return True
    return False


def test_beside_the_dps_every_branch_is_a_line_to_the_end():
    cd = pf.campbell(string.family(), "Omega", (1.0128, 1.5), p_eval=np.linspace(1.0128, 1.5, 50), window=(-0.5, 6.5))
    assert cd.status == "completed"
    assert all(on_lines(br) for br in cd.branches)
    forward = sorted(br.eigenvalue[-1].imag for br in cd.branches if br.eigenvalue[0].imag > 1)
    assert np.allclose(forward, [2.5, 5.0, 7.5], atol=1e-10)  # n = 1, 2, 3 at Omega = 1.5


def test_on_the_dps_each_start_splits_along_its_line_and_the_steep_one():
    fam = string.family()
    values = {**fam.resolve({}, free=("Omega",)), "Omega": 1.01}
    for n in (1, 2, 3):  # the slopes of the degenerate perturbation problem: the forward line's and the steep one's
        slopes = sorted((s for _, s in degenerate_slopes(fam, "Omega", values, 2.01j * n)), key=lambda s: s.imag)
        assert np.allclose(slopes, [1j * n, 201j * n], atol=1e-6)
    # the steep lines, Omega - 1 apart with one eigenvector, are not followed far (the failure is said); the forward
    # lines are, to the end
    with pytest.warns(pf.PathfollowWarning, match="branches failed"):
        cd = pf.campbell(fam, "Omega", (1.01, 1.011), p_eval=np.linspace(1.01, 1.011, 5), window=(1.0, 6.5))
    for n in (1, 2, 3):
        starts = [br for br in cd.branches if abs(br.eigenvalue[0] - 2.01j * n) <= 1e-10]
        assert len(starts) == 2
        forward = [br for br in starts if br.status == "completed" and abs(br.p[-1] - 1.011) <= 1e-12]
        assert len(forward) == 1 and np.allclose(forward[0].eigenvalue, 1j * n * (1 + forward[0].p), rtol=0, atol=1e-10)
