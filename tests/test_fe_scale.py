"""The scale path on a finite-element rotor (sparse family, ``method="track"``, sparse EP location) against
independent dense references on the same matrices.

The rotor of ``benchmarks/fe_rotor_scale.py`` (``fe_rotor.scale_rotor``: a 6 m shaft, four large disks, three
damped bearings) on coarse meshes. References: numpy/scipy ``eig`` of the companion matrix at every speed of a
sweep four times finer, the six wanted branches matched from speed to speed by the Hungarian method on
``|dlam| / |lam| + 1 - MAC`` (its steps are short enough for that to hold through the veering near 1,030-1,060
rad/s): every branch point must be its own fine track's eigenvalue. An EP of the (Omega, asym) plane found by
``find_eps`` from the isotropic undamped rotor's DP is checked by dense linear algebra: two companion
eigenvalues meet there (to the square root of the rounding, as at any EP), ``L(lam)`` has a one-dimensional
null space (singular values), and the Jordan chain ``L v + L' u = 0`` holds.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
from scipy.optimize import linear_sum_assignment

import pathfollow as pf
from problems import fe_rotor

FIXED = {"asym": 0.7}


def companion(fam, values):
    """Eigenvalues and unit eigenvectors (``u`` parts) of the companion matrix ``[[0, I], [-M^-1 K, -M^-1 C]]``,
    scipy eig (the pencil ``(A, B)`` with ``M`` in ``B`` is solved by QZ 1e4 times less accurately here: the
    stiffness is 1e12 times the mass)."""
    K, C, M = (A.toarray() for A in fam.matrices(fam.resolve(values)))
    n = len(K)
    lam, Z = sla.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))
    U = Z[:n]
    return lam, U / np.linalg.norm(U, axis=0)


def fine_sweep(fam, grid, lam, U):
    """The branches from ``(lam, U)`` at ``grid[0]`` followed over ``grid`` by dense eig and Hungarian matching."""
    tracks = [lam]
    for p in grid[1:]:
        new, V = companion(fam, {**FIXED, "Omega": p})
        cost = np.abs(lam[:, None] - new[None, :]) / np.abs(lam)[:, None] + 1 - np.abs(U.conj().T @ V) ** 2
        cols = linear_sum_assignment(cost)[1]
        lam, U = new[cols], V[:, cols]
        tracks.append(lam)
    return np.array(tracks)


@pytest.mark.parametrize("method", ["auto", "arclength"])
def test_lowest_branches_are_the_fine_dense_sweeps_tracks(method, monkeypatch):
    """Both methods from the doublets at rest, the arclength one without a single LU of its real-ified system
    (``2n + 3`` unknowns, whose dense border rows fill a sparse LU): every LU it makes is ``n x n`` (``L``
    shifted off the eigenvalue, a band LU here) or ``(n + 2) x (n + 2)`` (the Jordan chain at an EP)."""
    fam = fe_rotor.scale_rotor(29).family()  # 120 DOF: sparse (a companion of 240), tracked with a band LU
    sizes = []  # (of every LU: general sparse ones, and the band LUs of tracking and of the arclength Jacobian)
    made, banded = pf.linalg.Factorization.__init__, pf.band.Band.factor
    monkeypatch.setattr(
        pf.linalg.Factorization, "__init__", lambda lu, A, *a, **k: sizes.append(A.shape[0]) or made(lu, A, *a, **k)
    )
    monkeypatch.setattr(pf.band.Band, "factor", lambda band, e, p, n: sizes.append(n) or banded(band, e, p, n))
    speeds = np.linspace(0.0, 1200.0, 13)
    cd = pf.campbell(fam, "Omega", (0.0, 1200.0), fixed=FIXED, p_eval=speeds, n_modes=6, method=method)
    assert cd.success and len(cd.branches) == 6
    if method == "arclength":
        assert sizes and max(sizes) <= fam.n + 2
    got = np.array([br.eigenvalue for br in cd.branches]).T
    lam, U = companion(fam, {**FIXED, "Omega": 0.0})
    lowest = np.argsort(np.where(lam.imag > 0, lam.imag, np.inf))[:6]
    fine = fine_sweep(fam, np.linspace(0.0, 1200.0, 4 * 12 + 1), lam[lowest], U[:, lowest])[::4]
    own = [int(np.argmin(np.abs(fine[0] - z))) for z in got[0]]
    assert sorted(own) == list(range(6))  # the six lowest modes at rest
    assert np.all(np.abs(got - fine[:, own]) <= 1e-8 * np.abs(got))  # each at its own track at every speed


def test_eps_in_the_speed_asymmetry_plane_are_defective_double_eigenvalues(fe_rotor_eps):
    fam, search = fe_rotor_eps
    assert len(search) == 2, search.message  # the pair unfolding from the DP, one on either side of asym = 1
    assert sorted(np.sign([ep.params["asym"] - 1.0 for ep in search])) == [-1.0, 1.0]
    for ep in search:
        assert ep.success and ep.defective, ep.message
        lam0 = ep.eigenvalue
        lam, _ = companion(fam, ep.params)
        near = np.sort(np.abs(lam - lam0)) / abs(lam0)
        assert near[1] <= 1e-5 and near[2] >= 1e-3  # exactly two eigenvalues meet (split by rounding ~ sqrt(eps))
        L = fam.matrix(lam0, ep.params).toarray()
        s = np.linalg.svd(L, compute_uv=False)
        assert s[-1] <= 1e-12 * s[0] and s[-2] >= 1e3 * s[-1]  # one eigenvector: a Jordan block, not a DP
        u, v = ep.eigenvector, ep.generalized_eigenvector
        chain = L @ v + fam.dlam(lam0, ep.params).toarray() @ u
        assert np.linalg.norm(chain) <= 1e-10 * np.linalg.norm(L, 2) * np.linalg.norm(v)


def test_locate_ep_from_a_nearby_guess_on_the_sparse_family(fe_rotor_eps):
    """Newton on the sparse Jordan-chain system (bordered LUs with threshold pivoting) returns the same EP."""
    fam, search = fe_rotor_eps
    ep = search[0]
    guess = {
        "Omega": ep.params["Omega"] + 2.0,
        "asym": ep.params["asym"] * (1 + 1e-3),
        "lambda": ep.eigenvalue * (1 + 1e-4),
    }
    again = pf.locate_ep(fam, guess, ("Omega", "asym"), {"damping": 1.0})
    assert again.success and again.defective
    assert abs(again.params["Omega"] - ep.params["Omega"]) <= 1e-6 * ep.params["Omega"]
    assert abs(again.eigenvalue - ep.eigenvalue) <= 1e-8 * abs(ep.eigenvalue)


def test_arclength_branches_do_not_depend_on_the_unit_of_force():
    """The undamped isotropic rotor in newtons and in micronewtons (every matrix times 1e6): the same branches
    and crossings. In micronewtons the eigenpair system's stiffness rows are 1e18 beside its normalisation row,
    its bordered matrix's condition number 1e-23, yet the start is regular (its tangent is unique)."""
    base = fe_rotor.scale_rotor(49).family()
    fixed = {"asym": 1.0, "damping": 0.0}

    def in_units(factor: float):
        def parts(Omega):
            return base.matrices(base.resolve({**fixed, "Omega": Omega}))

        return pf.QuadraticFamily(
            factor * parts(0.0)[2],
            lambda Omega=0.0: factor * parts(Omega)[1],
            lambda Omega=0.0: factor * parts(Omega)[0],
        )

    speeds = np.linspace(1000.0, 1100.0, 6)
    diagrams = [
        pf.campbell(in_units(f), "Omega", (1000.0, 1100.0), p_eval=speeds, n_modes=4, method="arclength")
        for f in (1.0, 1e6)
    ]
    for cd in diagrams:
        assert cd.success and len(cd.branches) == 4, cd.message
    newtons, micro = (np.array([br.eigenvalue for br in cd.branches]) for cd in diagrams)
    assert np.all(np.abs(newtons - micro) <= 1e-9 * np.abs(newtons))
    assert [round(c.p, 6) for c in diagrams[0].crossings] == [round(c.p, 6) for c in diagrams[1].crossings]


def test_arclength_starts_from_an_exact_doublet_of_a_sparse_family():
    """The isotropic undamped rotor at rest has exact doublets: the eigenpair system is singular there, which the
    start's rcond test must see (its solves from a shifted LU and GMRES would otherwise put the estimate at
    their 1e-12 backward error), so that the branch leaves the doublet by the degenerate perturbation problem."""
    from pathfollow.eigenbranch import EigenSystem
    from pathfollow.linalg import bordered

    fam = fe_rotor.scale_rotor(29).family()
    iso = {"asym": 1.0, "damping": 0.0}
    lam, U = companion(fam, {**iso, "Omega": 0.0})
    first = np.argsort(np.where(lam.imag > 0, lam.imag, np.inf))[0]
    assert np.sort(np.abs(lam - lam[first]))[1] <= 1e-8 * abs(lam[first])  # a doublet
    u = U[:, first]
    system = EigenSystem(fam, "Omega", fam.resolve({**iso, "Omega": 0.0}), u / np.vdot(u, u))
    Fx, Fp = system.jac(system.pack(u / np.vdot(system.c, u), complex(lam[first])), 0.0)
    border = np.r_[np.zeros(Fx.shape[0]), 1.0] * float(abs(bordered(Fx, Fp, np.r_[np.zeros(Fx.shape[0]), 1.0])).max())
    assert Fx.factor_full(Fp, border).rcond(bordered(Fx, Fp, border)) <= 1e-13
    cd = pf.campbell(
        fam, "Omega", (0.0, 50.0), fixed=iso, p_eval=np.linspace(0.0, 50.0, 6), n_modes=2, method="arclength"
    )
    assert cd.success and len(cd.branches) == 2, cd.message
    dense = companion(fam, {**iso, "Omega": 50.0})[0]
    for br in cd.branches:
        assert np.min(np.abs(dense - br.eigenvalue[-1])) <= 1e-8 * abs(br.eigenvalue[-1])
