"""The engineer's view of a Campbell diagram: the lowest modes, whirl direction, damping ratio and log decrement,
critical speeds, on a rigid rotor in SI units (references derived here, independent of the code under test).

The rotor: mass m, transverse and polar inertia Id, Ip, spinning at Omega about z, on two isotropic bearings
(stiffness k) at z = -a and z = b. With translations x, y and tilts theta (about x), psi (about y), the angular
momentum ``Id theta' e_x + Id psi' e_y + Ip Omega e_z'`` with the tilted axis ``e_z' = (psi, -theta, 1)`` gives
``Id psi'' - Ip Omega theta' = M_y`` and ``Id theta'' + Ip Omega psi' = M_x``; a bearing moves by
``(x + z psi, y - z theta)``. Positive Omega turns x towards y, so a forward whirl orbits from x to y, and the
physics says which way a whirl goes without any orbit: gyroscopic stiffening raises the frequencies of the
forward whirls and lowers the backward ones. With bearing damping c the log decrement is
``-2 pi Re lam / Im lam`` and the damping ratio ``-Re lam / |lam|`` (their definitions, checked against
numpy eig of the companion matrix). A critical speed ``Omega_c`` for 1x excitation has ``i Omega_c`` as an
eigenvalue at ``Omega = Omega_c`` (checked with numpy eig).
"""

from __future__ import annotations

import numpy as np
import pytest

import pathfollow as pf

M_, ID, IP, K_, A_, B_ = 10.0, 0.5, 0.8, 1e5, 0.3, 0.5  # kg, kg m^2, kg m^2, N/m, m, m


def rigid_rotor(c: float = 0.0) -> pf.QuadraticFamily:
    z = np.array([-A_, B_])
    s0, s1, s2 = 2 * K_, K_ * z.sum(), K_ * (z**2).sum()
    # q = (x, y, theta, psi): forces -k (x + z psi), -k (y - z theta); M_y = z F_x, M_x = -z F_y
    K = np.array([[s0, 0, 0, s1], [0, s0, -s1, 0], [0, -s1, s2, 0], [s1, 0, 0, s2]])
    C0 = (c / K_) * K  # bearing damping proportional to the bearing stiffness
    G = np.zeros((4, 4))
    G[2, 3], G[3, 2] = IP, -IP  # Id theta'' + Ip Omega psi' ; Id psi'' - Ip Omega theta'
    M = np.diag([M_, M_, ID, ID])
    return pf.QuadraticFamily(M, lambda Omega=0.0: C0 + Omega * G, K)


def companion_eigenvalues(fam, Omega):
    K, C, M = fam.matrices({"Omega": Omega})
    n = len(M)
    return np.linalg.eigvals(
        np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    )


@pytest.mark.parametrize("method", ["auto", "arclength"])
def test_lowest_modes_and_their_whirl(method):
    fam = rigid_rotor()
    span = (0.0, 600.0)  # rad/s
    cd = pf.campbell(fam, "Omega", span, n_modes=4, method=method, p_eval=np.linspace(*span, 61))
    assert cd.success and len(cd.branches) == 4
    at_rest = np.sort(companion_eigenvalues(fam, 0.0).imag)
    assert np.allclose(np.sort([b.eigenvalue[0].imag for b in cd.branches]), at_rest[at_rest > 0], rtol=1e-10)
    for b in cd.branches:
        whirl = b.whirl([(0, 1)])
        rising = b.frequency[-1] > b.frequency[1]
        assert set(whirl[1:]) == {"forward" if rising else "backward"}, (b.frequency[[0, -1]], set(whirl[1:]))
    # the lowest mode alone is one member of a doublet at rest: both are kept (a doublet is never split)
    assert len(pf.campbell(fam, "Omega", span, n_modes=1, method=method, p_eval=np.linspace(*span, 61)).branches) == 2


def test_lowest_modes_of_a_sparse_model_on_the_tracker():
    import scipy.sparse as sp

    K, G, M = rigid_rotor().matrices({"Omega": 1.0})
    fam = pf.QuadraticFamily(sp.csr_matrix(M), lambda Omega=0.0: sp.csr_matrix(Omega * G), sp.csr_matrix(K))
    cd = pf.campbell(fam, "Omega", (0.0, 600.0), p_eval=np.linspace(0, 600, 31), n_modes=4)  # the doublets at rest
    assert cd.success and len(cd.branches) == 4
    for b in cd.branches:
        assert set(b.whirl([(0, 1)])[1:]) == {"forward" if b.frequency[-1] > b.frequency[1] else "backward"}


def test_damping_ratio_log_decrement_and_critical_speeds():
    fam = rigid_rotor(c=200.0)  # N s/m
    cd = pf.campbell(fam, "Omega", (0.0, 600.0), n_modes=4)
    lam = companion_eigenvalues(fam, 600.0)
    for b in cd.branches:
        z = lam[np.argmin(np.abs(lam - b.eigenvalue[-1]))]
        assert abs(b.eigenvalue[-1] - z) <= 1e-9 * abs(z)
        assert abs(b.damping_ratio[-1] + z.real / abs(z)) <= 1e-9
        assert abs(b.log_decrement[-1] + 2 * np.pi * z.real / z.imag) <= 1e-9
    crits = cd.critical_speeds()
    assert crits
    for c in crits:
        assert np.min(np.abs(companion_eigenvalues(fam, c.p).imag - c.p)) <= 1e-7 * c.p


def test_n_modes_refuses_mixing_with_other_selections():
    with pytest.raises(pf.InvalidInputError, match="n_modes"):
        pf.campbell(rigid_rotor(), "Omega", (0, 100), n_modes=2, window=(0, 100))
    with pytest.raises(pf.InvalidInputError, match="positive integer"):
        pf.campbell(rigid_rotor(), "Omega", (0, 100), n_modes=0)
    with pytest.raises(pf.InvalidInputError, match="pairs"):
        pf.campbell(rigid_rotor(), "Omega", (0, 100), n_modes=2).branches[0].whirl([(0, 9)])


def test_rigid_body_modes_are_left_out_and_a_singular_shift_moved():
    """A free-free chain of 300 unit masses and springs 1e4 (1 + 0.01 Omega) N/m: K is singular (a rigid-body
    mode), and the frequencies are ``sqrt(1e4 (1 + 0.01 Omega) (2 - 2 cos(j pi / n)))``, j = 1, 2, ... (the
    Neumann Laplacian's eigenvalues)."""
    import scipy.sparse as sp

    n = 300
    L = sp.diags([-np.ones(n - 1), 2 * np.ones(n), -np.ones(n - 1)], [-1, 0, 1]).tolil()
    L[0, 0] = L[-1, -1] = 1
    K = 1e4 * sp.csr_matrix(L)
    fam = pf.QuadraticFamily(
        sp.identity(n, format="csr"), lambda Omega=0.0: sp.csr_matrix((n, n)), lambda Omega=0.0: K * (1 + 0.01 * Omega)
    )
    exact = lambda j, Omega: np.sqrt(1e4 * (1 + 0.01 * Omega) * (2 - 2 * np.cos(j * np.pi / n)))
    for options in ({"k": 6, "shift": 0.0}, {"n_modes": 3}):  # (shift 0 is the rigid-body eigenvalue itself)
        cd = pf.campbell(fam, "Omega", (0.0, 1.0), p_eval=np.linspace(0, 1, 11), **options)
        assert cd.success
        f = np.sort([b.frequency[-1] for b in cd.branches if b.frequency[-1] > 0])
        assert np.allclose(f, exact(np.arange(1, len(f) + 1), 1.0), rtol=1e-9) and len(f) >= 2
