"""Campbell diagrams of a finite-element rotor in SI units: the doublets at rest start every method.

Friswell et al. (2010) Example 5.9.1 (``problems.fe_rotor``: isotropic bearings, so every lateral mode is a
doublet at Omega = 0 that the gyroscopic forces split) on a mesh of 100 Timoshenko elements (404 DOF,
``|K| ~ 1e10`` N/m): with ``n_modes=8`` every method follows all eight branches from the doublets, and their
frequencies at 4,000 rev/min are those of numpy ``eig`` of the companion matrix there (independent of the
code under test). The 6-element mesh's values at 4,000 rev/min (85.39, 87.80, 251.78, 294.71 rad/s; ROSS's
test suite, from the book) hold for the fine mesh to the printed digits for the lowest four.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp
from references import companion_eigenvalues, fine_tracks
from scipy.optimize import brentq

import pathfollow as pf
from problems import fe_rotor


@pytest.fixture(scope="module")
def rotor():
    fam = fe_rotor.friswell_5_9_1(102).family()
    end = fe_rotor.rpm(4000)
    K, C, M = (A.toarray() for A in fam.matrices(fam.resolve({"Omega": end})))
    n = len(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    reference = np.sort(lam.imag[lam.imag > 1e-3])[:8]
    return fam, end, reference


@pytest.mark.parametrize("method", ["auto", "track", "arclength"])
def test_every_branch_starts_from_the_doublets(rotor, method):
    fam, end, reference = rotor
    p_eval = None if method == "arclength" else np.linspace(0.0, end, 21)
    cd = pf.campbell(fam, "Omega", (0.0, end), p_eval=p_eval, n_modes=8, method=method)
    assert cd.success, cd.message
    assert len(cd.branches) == 8
    final = np.sort([b.frequency[-1] for b in cd.branches])
    assert np.allclose(final, reference, rtol=1e-8)
    assert np.allclose(final[:4], [85.39, 87.80, 251.78, 294.71], atol=0.01)


def test_whirl_of_the_damped_bearing_rotor_and_the_engineers_plot(tmp_path):
    """Example 5.9.5 (damped bearings): each doublet at rest splits into a forward and a backward whirl, and
    gyroscopic stiffening puts the forward one above (in its third pair both frequencies rise: the damped
    frequencies of heavily damped bearings); the plot in rev/min and Hz draws."""
    import matplotlib

    matplotlib.use("Agg")
    r = fe_rotor.friswell_5_9_5()
    end = fe_rotor.rpm(4000)
    assert abs(pf.units.to_rad_per_s(4000, "rpm") - end) <= 1e-12 * end
    cd = pf.campbell(r.family(), "Omega", (0.0, end), p_eval=np.linspace(0, end, 41), n_modes=6)
    start = np.array([b.frequency[0] for b in cd.branches])
    for i in range(len(cd.branches)):
        (j,) = [j for j in range(len(cd.branches)) if j != i and abs(start[j] - start[i]) <= 1e-6 * start[i]]
        whirl = [set(cd.branches[k].whirl(r.lateral_pairs)[1:]) for k in (i, j)]
        assert sorted(map(tuple, whirl)) == [("backward",), ("forward",)]
        above = cd.branches[i].frequency[-1] > cd.branches[j].frequency[-1]
        assert whirl[0] == {"forward" if above else "backward"}
        assert np.all(cd.branches[i].log_decrement > 0)  # damped bearings: every mode decays
    fig = pf.plot_rotor_campbell(cd, whirl=r.lateral_pairs, harmonics=(1, 2))
    fig.savefig(tmp_path / "campbell.png")
    assert fig.axes[1].get_xlabel() == "speed (rpm)" and fig.axes[0].get_ylabel() == "frequency (Hz)"


def _one_bearing_rotor():
    disk = fe_rotor.Disk.from_geometry(3, 0.28, 0.05, 0.07)
    return fe_rotor.rotor(fe_rotor.uniform_shaft(1.5, 6, 0.05), [disk], [fe_rotor.Bearing(0, 1e6, 1e6)])


def _free_free_rotor():
    disks = [fe_rotor.Disk.from_geometry(2, 0.28, 0.05, 0.07), fe_rotor.Disk.from_geometry(4, 0.35, 0.05, 0.07)]
    return fe_rotor.rotor(fe_rotor.uniform_shaft(1.5, 6, 0.05), disks, [])


@pytest.mark.parametrize("method", ["auto", "eig", "track"])
def test_a_rotor_with_rigid_body_modes_on_every_method(method):
    """One bearing: the rotor can tilt about it freely (a singular K, four zero eigenvalues at rest, two of
    which the gyroscopic forces turn into a slow precession). Every method follows the 6 lowest elastic
    modes; their frequencies at the end are those of numpy eig of the companion matrix."""
    fam = _one_bearing_rotor().family(sparse=False)
    cd = pf.campbell(fam, "Omega", (0.0, 400.0), p_eval=np.linspace(0, 400, 21), n_modes=6, method=method)
    assert cd.success and len(cd.branches) == 6
    lam = companion_eigenvalues(fam, {"Omega": 400.0})
    for b in cd.branches:
        assert np.min(np.abs(lam - b.eigenvalue[-1])) <= 1e-8 * abs(b.eigenvalue[-1])


def test_a_free_free_rotor_keeps_every_elastic_branch_and_its_identity():
    """No bearings: eight zero eigenvalues at rest (two translations and two tilts per plane, each a double
    zero), two of which become the rigid precession as the rotor spins. The default method (every
    eigenvalue at every speed) follows the other 2n - 8, through their crossings: at every speed they are
    the companion matrix's eigenvalues away from 0, and each stays on one track of an independent sweep
    eight times finer (0 identity errors)."""
    rotor = _free_free_rotor()
    fam = rotor.family(sparse=False)
    end = fe_rotor.rpm(4000)
    grid = np.linspace(0.0, end, 41)
    cd = pf.campbell(fam, "Omega", (0.0, end), p_eval=grid)
    assert cd.success, cd.message
    assert len(cd.branches) == 2 * fam.n - 8
    values = np.array([b.eigenvalue for b in cd.branches]).T  # (speed, branch)
    fine = np.linspace(0.0, end, 321)
    tracks = fine_tracks(fam, {}, fine)
    scale = np.max(np.abs(values))
    for k in (5, 40):
        lam = companion_eigenvalues(fam, {"Omega": grid[k]})
        moving = lam[np.abs(lam) > 1e-6 * scale]
        assert len(moving) == len(cd.branches) + 2  # (and the precession pair, from 0)
        assert np.max(np.min(np.abs(values[k][:, None] - moving[None, :]), axis=1)) <= 1e-9 * scale
    rows = tracks[::8]
    nearest = np.argmin(np.abs(rows[:, None, :] - values[:, :, None]), axis=2)  # (speed, branch) -> track
    assert np.all(np.min(np.abs(rows[:, None, :] - values[:, :, None]), axis=2) <= 1e-8 * scale)
    assert np.sum(nearest[2:] != nearest[1:-1]) == 0  # (at rest, on a doublet, either track is the branch's)


def _with_torsion(rotor, offset: float):
    """``rotor``'s lateral model beside an uncoupled torsional one (the shaft's elements as torsion rods with the
    disks' polar inertia, a soft coupling to ground at node 0), its second torsional frequency put a relative
    ``offset`` above the third lateral doublet at rest. Returns the family and that torsional frequency."""
    M, C, K = rotor.matrices()
    nodes, length, d = rotor.n_nodes, rotor.shaft[0].L, rotor.shaft[0].od
    J, material = np.pi * d**4 / 32, rotor.shaft[0].material
    Kt, Mt = np.zeros((nodes, nodes)), np.zeros((nodes, nodes))
    for e in range(nodes - 1):
        Kt[e : e + 2, e : e + 2] += material.G * J / length * np.array([[1, -1], [-1, 1]])
        Mt[e : e + 2, e : e + 2] += material.rho * J * length / 6 * np.array([[2, 1], [1, 2]])
    for disk in rotor.disks:
        Mt[disk.node, disk.node] += disk.Ip
    Kt[0, 0] += 1e5
    lateral = companion_eigenvalues(pf.QuadraticFamily(M, C, K), {})
    doublet = np.sort(lateral.imag[lateral.imag > 0])[4]
    torsion = np.sqrt(sla.eigh(Kt, Mt, eigvals_only=True))
    Kt *= (doublet * (1 + offset) / torsion[1]) ** 2
    block = lambda A, B: sp.block_diag([A, sp.csr_matrix(B)]).tocsr()
    fam = pf.QuadraticFamily(block(M, Mt), lambda Omega=0.0: block(C + Omega * rotor.G, 0 * Mt), block(K, Kt))
    return fam, doublet * (1 + offset)


@pytest.mark.parametrize("method", ["auto", "track", "arclength"])
def test_a_torsional_mode_beside_a_lateral_doublet_at_rest_is_crossed(method):
    """Example 5.9.1 with torsion: a torsional frequency a millionth above a lateral doublet at rest is no part
    of the doublet (it is a simple eigenvalue beside it), and the doublet's forward whirl crosses it just after
    the start. Every method ends on the companion matrix's 10 lowest frequencies and lists that crossing where
    the lateral model alone (numpy eig, root by brentq) reaches the torsional frequency."""
    rotor = fe_rotor.friswell_5_9_1()
    fam, omega_t = _with_torsion(rotor, 1e-6)
    end = fe_rotor.rpm(4000)
    p_eval = None if method == "arclength" else np.linspace(0.0, end, 21)
    cd = pf.campbell(fam, "Omega", (0.0, end), p_eval=p_eval, n_modes=10, method=method)
    assert cd.success and len(cd.branches) == 10
    lam = companion_eigenvalues(fam, {"Omega": end})
    assert np.allclose(np.sort([b.frequency[-1] for b in cd.branches]), np.sort(lam.imag[lam.imag > 0])[:10], rtol=1e-8)
    M, C, K = rotor.matrices()
    forward = lambda Omega: np.sort(
        (z := companion_eigenvalues(pf.QuadraticFamily(M, C + Omega * rotor.G, K), {})).imag[z.imag > 0]
    )[5]
    crossing = brentq(lambda Omega: forward(Omega) - omega_t, 0.0, 1.0, xtol=1e-14)
    found = [c for c in cd.crossings if c.p > 0 and abs(c.eigenvalue.imag - omega_t) <= 1e-6 * omega_t]
    assert len(found) == 1 and abs(found[0].p - crossing) <= 1e-9


def test_track_evaluates_a_callable_model_about_once_per_speed():
    """A model given as callables (an FE export wrapped by the user) is evaluated where the tracker steps and once
    more per output speed for the Krein signs: at most 3 times per speed over 8 branches (was 5, once per branch
    and value for the signs)."""
    rotor = fe_rotor.friswell_5_9_1()
    M, C, K = rotor.matrices()
    calls = [0]

    def stiffness(Omega=0.0):
        calls[0] += 1
        return K

    fam = pf.QuadraticFamily(M, lambda Omega=0.0: C + Omega * rotor.G, stiffness)
    speeds = np.linspace(0.0, fe_rotor.rpm(4000), 41)
    cd = pf.campbell(fam, "Omega", (speeds[0], speeds[-1]), p_eval=speeds, n_modes=8, method="track")
    assert cd.success and len(cd.branches) == 8
    assert calls[0] <= 3 * len(speeds)
    assert all(k in (-1, 1) for b in cd.branches for k in b.krein[1:])  # (undamped: every sign defined)
