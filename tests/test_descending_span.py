"""A diagram swept downwards (span ``(b, a)``, ``b > a``) finds what the same diagram swept upwards finds (the sparse
crossing search both ways: ``tests/test_steep_crossings.py``)."""

import numpy as np
import pytest

import pathfollow as pf
from problems import rotor6


@pytest.mark.parametrize("method", ["eig", "arclength"])
def test_rotor_crossings_and_critical_speeds_either_way(method):
    # (0.2, 0.9): the DP of (p5) at Omega = 2/3 (lam = 5i/3), and the critical speed Omega = 0.5 of lam = i (1 - Omega)
    diagrams = [
        pf.campbell(rotor6.family(), "Omega", span, p_eval=np.linspace(*span, 8), window=(0.0, 4.0), method=method)
        for span in ((0.2, 0.9), (0.9, 0.2))
    ]
    up, down = ([(c.kind, round(c.p, 9), complex(np.round(c.eigenvalue, 9))) for c in cd.crossings] for cd in diagrams)
    assert up == down and [(k, p) for k, p, _ in up] == [("crossing", round(2 / 3, 9))]
    speeds = [sorted(round(c.p, 9) for c in cd.critical_speeds()) for cd in diagrams]
    assert speeds[0] == speeds[1] == [0.5]
