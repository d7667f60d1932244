"""Fixtures shared by test files."""

import numpy as np
import pytest

import pathfollow as pf
from problems import fe_rotor


@pytest.fixture(scope="session")
def fe_rotor_eps():
    """``(family, find_eps result)``: the EPs of the (Omega, asym) plane of the 400-DOF finite-element rotor
    (``fe_rotor.scale_rotor(99)``) unfolding from the isotropic undamped rotor's DP (``verify=False``)."""
    fam = fe_rotor.scale_rotor(99).family()
    window = {"Omega": (950.0, 1150.0), "frequency": (200.0, 260.0)}
    search = pf.find_eps(
        fam,
        ("Omega", "asym"),
        {"damping": 1.0},
        window,
        base={"asym": 1.0, "damping": 0.0},
        verify=False,
        progress=False,
        n_modes=4,
        p_eval=np.linspace(950.0, 1150.0, 11),
    )
    return fam, search
