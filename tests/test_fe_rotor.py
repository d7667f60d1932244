"""The finite-element rotor (problems/fe_rotor.py) against the rotor of Friswell, Penny, Garvey & Lees,
*Dynamics of Rotating Machines* (Cambridge 2010), section 5.9: a 1.5 m steel shaft of 50 mm diameter, six
Timoshenko elements (the textbook's mesh), disks of 280 and 350 mm at 0.5 and 1 m, bearings at the ends.

Reference numbers and their sources
-----------------------------------
The textbook itself could not be consulted here. Its examples' natural frequencies are pinned in the test
suite of ROSS (github.com/petrobras/ross), file ``ross/tests/test_examples.py``, added by commit 9a01394d
(2019-03-03, "Implementing some test examples from Frisswell textbook"), when ROSS's elements had the four
lateral degrees of freedom per node that the textbook's (and this) model has:

* Example 5.9.1 (isotropic, 1 MN/m; ``test_example1_*``), rad/s:
  0 rev/min 86.66, 86.66, 274.31, 274.31, 716.78, 716.78; 4,000 rev/min 85.39, 87.80, 251.78, 294.71, 600.18,
  827.08. (Commit 9d9918bc, 2024-11-01, replaced one entry of each by 650.41 rad/s, a torsional mode of
  ROSS's newer six-DOF element; ROSS's docs/validation.ipynb prints that list as the book's, which it cannot
  be for a lateral model: the 2019 list is used here.)
* Example 5.9.2 (kxx = 1, kyy = 0.8 MN/m; ``test_example3_*``), rad/s: 0 rev/min 82.65, 86.66, 254.52,
  274.31, 679.49, 716.79; 4,000 rev/min 82.33, 86.86, 239.64, 287.25, 583.49, 806.89.
* Example 5.9.3 (kxx = 1, kyy = 0.2 MN/m; ``test_example5_w_equals4000rpm``), Hz at 4,000 rev/min: 8.545,
  13.77, 22.35, 44.06, 78.76, 120.4. (ROSS divides them by 2 pi and compares with rtol = 1, so ROSS itself
  does not check them; as Hz they are reproduced here to every printed digit.)
* Example 5.9.4 (``test_example6_w_equals4000rpm``), Hz: 11.66, 14.80, 33.97, 49.19, 97.97, 126.61. ROSS
  labels them 4,000 rev/min, again with rtol = 1; they are the 0 rev/min frequencies of symmetric
  cross-coupling kxy = kyx = 0.5 MN/m (reproduced to every printed digit), not those at 4,000 rev/min.
* Example 5.9.5 (isotropic, 1 MN/m and 3 kN s/m; ``test_example4_*``), Hz, natural ``|lam|`` and damped
  ``Im lam``: 0 rev/min 13.91, 13.91, 48.18, 48.18, 137.06, 137.06 and 13.89, 13.89, 46.54, 46.54, 103.22,
  103.22; 4,000 rev/min 13.70, 14.09, 43.61, 52.18, 122.37, 149.81 and 13.68, 14.07, 41.98, 50.65, 104.25,
  105.66.

Whether the two-decimal rad/s lists were transcribed from the book or are ROSS's own output rounded cannot be
told from ROSS's repository (they agree with ROSS's output; the four-figure Hz lists of 5.9.3 and 5.9.4 read
like printed values). The printed digits are those of the six-element mesh (ROSS runs its 5.9.2 and 5.9.3 tests
on 48 elements, where e.g. the fifth frequency of 5.9.2 at 4,000 rev/min is 583.40 rad/s, with rtol = 1e-3, which
passes either way). ROSS's validation page (docs/validation.ipynb, PR #1337) states that ROSS agrees with
the book's Example 5.9.1 "within the rounding of the values printed in the book".

Tolerance: one unit in the last printed digit. The lists are rounded, but not all of them the same way
(716.786... is printed 716.78 in one test and 716.79 in another), so half a unit is too tight for some entries.

Independent implementation (many digits): ROSS's ``ross/tests/test_rotor_assembly.py`` prints its damped
frequencies of the Example 5.9.2 rotor (fixtures rotor3/rotor4, six 0.25 m elements) to eight decimals:
``test_campbell`` at 0, 150 and 300 rad/s and ``test_kappa_rotor3`` at 2000 rad/s (one torsional entry,
650.40786626, left out). The disk inertias are checked against the station table of the commercial code
RAPPID for ROSS's ``rotor_example()`` (two 280 mm disks), printed in ROSS's docs/validation.ipynb (from
github.com/petrobras/ross/discussions/911).

Frequencies here come from numpy/scipy ``eig`` of the companion matrix of the assembled matrices, independent
of pathfollow's solvers; :func:`pathfollow.campbell` must reproduce them at the ends of its span.
"""

import dataclasses
import time

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.sparse as sp

import pathfollow as pf
from problems import fe_rotor as fr

OMEGA_4000 = 4000 * 2 * np.pi / 60
HZ = 2 * np.pi


def companion(rotor, **values):
    """Every eigenvalue of ``M lam^2 + C lam + K`` at ``values``: scipy eig of the companion matrix."""
    M, C, K = (A.toarray() for A in rotor.matrices(**values))
    n = len(M)
    return sla.eigvals(np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]]))


def upper(lam, count=6):
    """The ``count`` eigenvalues of positive imaginary part lowest in frequency, by frequency."""
    lam = lam[lam.imag > 0]
    return lam[np.argsort(lam.imag)][:count]


def assert_printed(computed, printed, what):
    """``computed`` equals each printed value to one unit in its last printed digit."""
    for c, p in zip(computed, printed, strict=True):
        digits = len(p.split(".")[1]) if "." in p else 0
        assert abs(c - float(p)) <= 10.0**-digits * (1 + 1e-9), f"{what}: computed {c:.6f}, printed {p}"


# ---------------------------------------------------------------------------------------------- published frequencies
PUBLISHED_RAD_S = {
    # example: (rotor, {rev/min: printed frequencies in rad/s})
    "5.9.1": (
        fr.friswell_5_9_1,
        {0: "86.66 86.66 274.31 274.31 716.78 716.78", 4000: "85.39 87.80 251.78 294.71 600.18 827.08"},
    ),
    "5.9.2": (
        fr.friswell_5_9_2,
        {0: "82.65 86.66 254.52 274.31 679.49 716.79", 4000: "82.33 86.86 239.64 287.25 583.49 806.89"},
    ),
}


@pytest.mark.parametrize("example, speed", [(e, s) for e, (_, d) in PUBLISHED_RAD_S.items() for s in d])
def test_undamped_natural_frequencies_rad_s(example, speed):
    make, printed = PUBLISHED_RAD_S[example]
    lam = upper(companion(make(), Omega=speed * 2 * np.pi / 60))
    assert np.all(np.abs(lam.real) <= 1e-9 * np.abs(lam))  # undamped, gyroscopic: purely imaginary
    assert_printed(lam.imag, printed[speed].split(), f"Example {example} at {speed} rev/min (rad/s)")


def test_mixed_modes_5_9_3_hz():
    lam = upper(companion(fr.friswell_5_9_3(), Omega=OMEGA_4000))
    assert_printed(lam.imag / HZ, "8.545 13.77 22.35 44.06 78.76 120.4".split(), "Example 5.9.3 at 4000 rev/min (Hz)")


def test_cross_coupled_5_9_4_hz_at_rest():
    lam = upper(companion(fr.friswell_5_9_4(), Omega=0.0))
    assert_printed(lam.imag / HZ, "11.66 14.80 33.97 49.19 97.97 126.61".split(), "Example 5.9.4 at 0 rev/min (Hz)")


@pytest.mark.parametrize(
    "speed, natural, damped",
    [
        (0, "13.91 13.91 48.18 48.18 137.06 137.06", "13.89 13.89 46.54 46.54 103.22 103.22"),
        (4000, "13.70 14.09 43.61 52.18 122.37 149.81", "13.68 14.07 41.98 50.65 104.25 105.66"),
    ],
)
def test_damped_bearings_5_9_5_hz(speed, natural, damped):
    lam = upper(companion(fr.friswell_5_9_5(), Omega=speed * 2 * np.pi / 60))
    assert np.all(lam.real < 0)
    assert_printed(np.abs(lam) / HZ, natural.split(), f"Example 5.9.5 at {speed} rev/min, |lam| (Hz)")
    assert_printed(lam.imag / HZ, damped.split(), f"Example 5.9.5 at {speed} rev/min, Im lam (Hz)")


@pytest.mark.parametrize(
    "Omega, ross",
    [
        (0.0, [82.65303734, 86.65811435, 254.52047828, 274.31285391, 679.48903239]),
        (150.0, [82.60929602, 86.68625235, 251.70037114, 276.87787937, 652.85679897]),
        (300.0, [82.48132723, 86.76734307, 245.49092844, 282.33294699, 614.05536277]),
        (2000.0, [77.37957042, 88.98733511566752]),
    ],
)
def test_eight_digits_of_an_independent_implementation(Omega, ross):
    # ROSS's Timoshenko element (Cowper's shear coefficient) is the same formulation: it agrees to its printed digits
    lam = upper(companion(fr.friswell_5_9_2(), Omega=Omega), len(ross))
    assert np.allclose(lam.imag, ross, rtol=0, atol=2e-8)


def test_disk_inertias_against_rappid_station_table():
    # RAPPID's stations 2 and 4 hold a 280 mm disk plus half of each neighbouring 0.25 m shaft element, lumped
    # (mass, polar, transverse inertia of a half: m/2, m/2 * 2 r^2/4 ... as ROSS's page lumps them). RAPPID's
    # table agrees with ROSS's data to 0.0081 % (ROSS's page; the codes' unit conversions): 0.01 % here
    disk = fr.Disk.from_geometry(2, od=0.28, id=0.05, width=0.07)
    half = fr.ShaftElement(0.125, 0.05).mass
    r2 = 0.05**2 / 16
    assert np.isclose(disk.m + 2 * half, 36.4237, rtol=1e-4, atol=0)
    assert np.isclose(disk.Ip + 2 * half * 2 * r2, 0.33076, rtol=1e-4, atol=0)
    assert np.isclose(disk.Id + 2 * half * (0.125**2 / 3 + r2), 0.19866, rtol=1e-4, atol=0)


def test_mesh_refinement_converges_from_above():
    # at rest the model is conservative and the consistent mass matrix a Rayleigh-Ritz one: refining lowers
    # every frequency; the textbook's six elements are within 0.05 % of 96 for the first six (0.1 % at speed)
    coarse, fine, finer = (upper(companion(fr.friswell_5_9_1(n), Omega=0.0)).imag for n in (6, 24, 96))
    assert np.all(fine <= coarse * (1 + 1e-12)) and np.all(finer <= fine * (1 + 1e-12))
    assert np.all(coarse - finer <= 5e-4 * finer)
    at_speed = [upper(companion(fr.friswell_5_9_1(n), Omega=OMEGA_4000)).imag for n in (6, 96)]
    assert np.all(np.abs(at_speed[0] - at_speed[1]) <= 1e-3 * at_speed[1])


# ---------------------------------------------------------------------------------------- pathfollow's Campbell diagram
@pytest.mark.parametrize("make", [fr.friswell_5_9_1, fr.friswell_5_9_2, fr.friswell_5_9_3, fr.friswell_5_9_5])
def test_campbell_eig_reproduces_the_span_ends(make):
    rotor = make()
    cd = pf.campbell(rotor.family(sparse=False), "Omega", (0.0, OMEGA_4000), method="eig")
    assert cd.success and len(cd.branches) == 2 * rotor.ndof
    for k, Omega in ((0, 0.0), (-1, OMEGA_4000)):
        assert all(br.p[k] == Omega for br in cd.branches)
        # (by frequency: the real parts of the undamped rotor's eigenvalues are rounding, sort_complex's first key)
        got = np.array([br.eigenvalue[k] for br in cd.branches])
        want = companion(rotor, Omega=Omega)
        got, want = got[np.argsort(got.imag)], want[np.argsort(want.imag)]
        assert np.allclose(got, want, rtol=0, atol=1e-9 * np.abs(want).max())


def test_campbell_default_method_on_the_sparse_family():
    rotor = fr.friswell_5_9_1()
    fam = rotor.family()
    assert fam.sparse
    cd = pf.campbell(fam, "Omega", (0.0, OMEGA_4000), p_eval=np.linspace(0, OMEGA_4000, 9), k=12, shift=300j)
    assert cd.success
    end = np.array([br.eigenvalue[-1] for br in cd.branches])
    assert_printed(
        np.sort(end.imag[end.imag > 0])[:6],
        "85.39 87.80 251.78 294.71 600.18 827.08".split(),
        "sparse Campbell diagram at 4000 rev/min",
    )


def test_internal_damping_destabilises_at_the_forward_critical_speeds():
    # with viscous internal damping only, a forward circular mode whirling at the spin speed does not strain the
    # rotating shaft, so lam = i Omega is an exact eigenvalue at each forward synchronous critical speed and the
    # mode turns unstable there (the classical result for a Jeffcott rotor with internal damping)
    rotor = fr.textbook_rotor(material=dataclasses.replace(fr.STEEL, eta=2e-4))
    cd = pf.campbell(rotor.family(sparse=False), "Omega", (0.0, 350.0), method="eig")
    onsets = sorted(e.p for e in cd.stability_events if e.direction == 1)
    # the synchronous critical speeds: K u = Omega^2 (M - i G) u; forward whirl: u_y = -i u_x
    M, _, K = (A.toarray() for A in fr.friswell_5_9_1().matrices())
    w2, U = sla.eig(K, M - 1j * rotor.G.toarray())
    x, y = rotor.dof(4, "x"), rotor.dof(4, "y")
    forward = [
        np.sqrt(w.real)
        for w, u in zip(w2, U.T)
        if abs(w.imag) < 1e-8 * abs(w)
        and w.real > 0
        and abs(u[y] + 1j * u[x]) < 1e-6 * abs(u[x])
        and np.sqrt(w.real) < 350.0
    ]
    assert len(onsets) == 2 and np.allclose(onsets, sorted(forward), rtol=1e-9)
    assert 86 < onsets[0] < 88  # just above the first forward natural frequency at rest, 86.66 rad/s
    for p in onsets:
        assert np.min(np.abs(companion(rotor, Omega=p) - 1j * p)) <= 1e-8 * p


# ---------------------------------------------------------------------------------------------- the parameters
def test_asym_scales_kyy():
    assert np.allclose(
        np.sort_complex(companion(fr.friswell_5_9_1(), asym=0.8)),
        np.sort_complex(companion(fr.friswell_5_9_2())),
        atol=1e-8,
    )
    fam, fam2 = fr.friswell_5_9_1().family(), fr.friswell_5_9_2().family()
    K = fam.matrices(fam.resolve({"asym": 0.8, "Omega": 100.0}))[0]
    K2 = fam2.matrices(fam2.resolve({"Omega": 100.0}))[0]
    assert abs(K - K2).max() <= 1e-9 * abs(K2).max()


def test_damping_scale_and_circulatory_kc():
    damped, undamped = fr.friswell_5_9_5(), fr.friswell_5_9_1()
    for scale in (0.0, 0.5):
        M, C, K = damped.matrices(Omega=100.0, damping=scale)
        assert abs(C - (scale * damped.C + 100.0 * undamped.G)).max() <= 1e-12
    # kc: kxy = kc, kyx = -kc at every bearing
    coupled = fr.textbook_rotor(1e6, 1e6, kxy=2e5, kyx=-2e5)
    K1 = undamped.matrices(Omega=50.0, kc=2e5)[2]
    assert abs(K1 - coupled.matrices(Omega=50.0)[2]).max() <= 1e-9
    assert np.max(upper(companion(undamped, Omega=50.0, kc=2e5), 12).real) > 0  # undamped + circulatory: flutter


def test_family_parameters_and_exact_derivatives():
    rotor = fr.textbook_rotor(cxx=1e3, material=dataclasses.replace(fr.STEEL, eta=1e-4))
    for fam in (rotor.family(), rotor.family(sparse=False)):
        assert set(fam.params) == {"Omega", "asym", "damping", "kc"}
        values = fam.resolve({"Omega": 200.0, "kc": 1e4})
        assert values == {"Omega": 200.0, "asym": 1.0, "damping": 1.0, "kc": 1e4}
        lam = 3.0 + 250j
        dense = lambda A: A.toarray() if sp.issparse(A) else np.asarray(A)
        want = lam * rotor.G.toarray() + rotor.K_c.toarray()
        assert np.allclose(dense(fam.dparam("Omega", lam, values)), want, rtol=0, atol=1e-9 * np.abs(want).max())
        assert np.allclose(dense(fam.dparam("kc", lam, values)), rotor.K_cross.toarray(), atol=1e-9)
    assert rotor.family(defaults={"Omega": 10.0}).defaults["Omega"] == 10.0


# -------------------------------------------------------------------------------------------- structure of the matrices
def test_symmetry_positivity_and_skew_symmetry():
    rotor = fr.textbook_rotor(1e6, 0.8e6, cxx=3e3, material=dataclasses.replace(fr.STEEL, eta=1e-4))
    M, K, G, Kc, Ci, C = (
        A.toarray() for A in (rotor.M, rotor.K + rotor.K_yy, rotor.G, rotor.K_c, rotor.C_internal, rotor.C)
    )
    norm = lambda A: np.abs(A).max()
    assert norm(M - M.T) <= 1e-14 * norm(M) and norm(K - K.T) <= 1e-14 * norm(K)
    assert norm(Ci - Ci.T) <= 1e-14 * norm(Ci) and norm(C - C.T) == 0
    assert norm(G + G.T) <= 1e-14 * norm(G) and norm(G) > 0
    assert norm(Kc + Kc.T) <= 1e-14 * norm(Kc) and norm(Kc) > 0
    assert np.linalg.eigvalsh(M).min() > 0
    assert np.linalg.eigvalsh(K).min() > 0  # supported: positive definite
    cross = rotor.K_cross.toarray()
    assert norm(cross + cross.T) == 0 and norm(cross) == 1


def test_element_options_shear_and_rotary_inertia():
    # Cowper's coefficient of a solid steel section (nu = 211 / (2 * 81.2) - 1); shear deformation and rotary
    # inertia each lower the frequencies, the gyroscopic matrix is the shaft's and the disks'
    element = fr.ShaftElement(0.25, 0.05)
    nu = 211 / 162.4 - 1
    assert np.isclose(element.kappa, 6 * (1 + nu) / (7 + 6 * nu), rtol=1e-14)
    assert np.isclose(fr.ShaftElement(0.25, 0.05, 1e-9).kappa, element.kappa, rtol=1e-12)
    assert np.isclose(element.phi, 12 * 211e9 * element.inertia / (element.kappa * 81.2e9 * element.area * 0.25**2))
    assert fr.ShaftElement(0.25, 0.05, shear=None).phi == 0.0

    def lowest(**options):
        shaft = fr.uniform_shaft(1.5, 6, 0.05, **options)
        disks = [fr.Disk.from_geometry(2, 0.28, 0.05, 0.07), fr.Disk.from_geometry(4, 0.35, 0.05, 0.07)]
        rotor = fr.rotor(shaft, disks, [fr.Bearing(0, 1e6), fr.Bearing(6, 1e6)])
        return upper(companion(rotor, Omega=0.0)).imag

    timoshenko, euler, no_rotary = lowest(), lowest(shear=None), lowest(rotary_inertia=False)
    assert np.all(euler > timoshenko) and np.all(no_rotary > timoshenko)
    assert fr.rotor(fr.uniform_shaft(1.5, 6, 0.05, gyroscopic=False)).G.nnz == 0


def test_rigid_body_modes_mass_and_polar_inertia():
    # a free shaft: the four rigid motions (x, y translations, two tilts) are exactly the null space of K
    rotor = fr.rotor(
        fr.uniform_shaft(1.5, 6, 0.05),
        [fr.Disk.from_geometry(2, 0.28, 0.05, 0.07), fr.Disk.from_geometry(4, 0.35, 0.05, 0.07)],
    )
    z, n = rotor.positions, rotor.ndof
    tx, ty, ta, tb = (np.zeros(n) for _ in range(4))
    tx[0::4] = 1
    ty[1::4] = 1
    ta[1::4], ta[2::4] = -z, 1  # rotation alpha about x: dy/dz = -alpha
    tb[0::4], tb[3::4] = z, 1  # rotation beta about y: dx/dz = beta
    K, M, G = rotor.K.toarray(), rotor.M.toarray(), rotor.G.toarray()
    for t in (tx, ty, ta, tb):
        assert np.abs(K @ t).max() <= 1e-6 * np.abs(K).max()
    assert np.sum(np.linalg.eigvalsh(K) < 1e-9 * np.abs(K).max()) == 4
    assert np.isclose(tx @ M @ tx, rotor.mass, rtol=1e-13) and np.isclose(ty @ M @ ty, rotor.mass, rtol=1e-13)
    shaft = rotor.shaft[0]
    polar = 2 * shaft.material.rho * shaft.inertia * 1.5 + sum(d.Ip for d in rotor.disks)
    assert np.isclose(ta @ G @ tb, polar, rtol=1e-12) and np.isclose(tb @ G @ ta, -polar, rtol=1e-12)
    assert abs(tx @ G @ ty) <= 1e-15


def test_sparse_assembly_is_linear_in_the_elements():
    sizes = [6, 60, 600, 6000]
    nnz = {}
    for n in sizes:
        rotor = fr.rotor(
            fr.uniform_shaft(1.5, n, 0.05),
            [fr.Disk.from_geometry(n // 3, 0.28, 0.05, 0.07)],
            [fr.Bearing(0, 1e6, kxy=1e5, cxx=1e3), fr.Bearing(n, 1e6)],
        )
        mats = (rotor.M, rotor.K, rotor.K_yy, rotor.K_cross, rotor.C, rotor.G)
        assert all(isinstance(A, sp.csr_matrix) and A.shape == (4 * (n + 1),) * 2 for A in mats)
        nnz[n] = np.array([A.nnz for A in mats])
        assert np.all(nnz[n] <= 32 * n + 16)  # at most an 8 x 8 block per element
    # nnz is affine in n: the same increment per element from 60 to 600 and from 600 to 6000
    assert np.all((nnz[6000] - nnz[600]) == 10 * (nnz[600] - nnz[60]))
    # a mesh no dense matrix could hold (400,004 DOFs: 1.3 TB dense) assembles in seconds
    start = time.perf_counter()
    big = fr.rotor(fr.uniform_shaft(1.5, 100_000, 0.05), [], [fr.Bearing(0, 1e6), fr.Bearing(100_000, 1e6)])
    assert big.ndof == 400_004 and big.M.nnz == 20 * 100_000 + 12
    assert time.perf_counter() - start < 60


def test_si_and_millimetre_tonne_units_agree():
    # the same rotor in (mm, t, s, N): E, G in N/mm^2, rho in t/mm^3, k in N/mm, c in N s/mm; rad/s unchanged
    mm = fr.Material(E=211e3, G=81.2e3, rho=7810e-12)
    si = fr.textbook_rotor(1e6, 0.8e6, cxx=3e3, kxy=1e5)
    shaft = fr.uniform_shaft(1500.0, 6, 50.0, material=mm)
    disks = [fr.Disk.from_geometry(2, 280.0, 50.0, 70.0, mm.rho), fr.Disk.from_geometry(4, 350.0, 50.0, 70.0, mm.rho)]
    bearings = [fr.Bearing(node, 1e3, 0.8e3, kxy=1e2, cxx=3.0) for node in (0, 6)]
    scaled = fr.rotor(shaft, disks, bearings)
    assert np.isclose(scaled.mass * 1e3, si.mass, rtol=1e-12)
    for values in ({"Omega": 0.0}, {"Omega": OMEGA_4000}, {"Omega": 300.0, "asym": 0.5, "damping": 2.0}):
        a = np.sort_complex(companion(si, **values))
        b = np.sort_complex(companion(scaled, **values))
        assert np.allclose(a, b, rtol=0, atol=1e-9 * np.abs(a).max())
    # kc is a stiffness: N/m in SI, N/mm in the scaled model
    a = np.sort_complex(companion(si, Omega=100.0, kc=2e5))
    b = np.sort_complex(companion(scaled, Omega=100.0, kc=2e2))
    assert np.allclose(a, b, rtol=0, atol=1e-9 * np.abs(a).max())
    assert np.isclose(fr.rpm(4000), OMEGA_4000)


# ---------------------------------------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "build, message",
    [
        (lambda: fr.ShaftElement(-0.25, 0.05), r"length L \(m\) must be > 0, got -0.25"),
        (lambda: fr.ShaftElement(0.0, 0.05), r"length L \(m\) must be > 0"),
        (lambda: fr.ShaftElement(0.25, 0.0), r"outer diameter od \(m\) must be > 0"),
        (lambda: fr.ShaftElement(0.25, 0.05, 0.06), r"inner diameter id = 0.06 m must be smaller than its outer"),
        (lambda: fr.ShaftElement(0.25, 0.05, -0.01), r"inner diameter id \(m\) must be >= 0"),
        (lambda: fr.ShaftElement(float("nan"), 0.05), r"length L \(m\) must be finite"),
        (lambda: fr.ShaftElement("1", 0.05), r"length L \(m\) must be a real number"),
        (
            lambda: fr.ShaftElement(0.25, 0.05, shear="timoshenko"),
            r"shear must be a shear coefficient \(a number\), 'cowper' or None",
        ),
        (lambda: fr.ShaftElement(0.25, 0.05, material="steel"), r"material must be a fe_rotor.Material"),
        (lambda: fr.Material(E=-211e9, G=81.2e9, rho=7810), r"Material.E must be > 0"),
        (lambda: fr.Material(E=211e9, G=81.2e9, rho=0), r"Material.rho must be > 0"),
        (lambda: fr.Material(E=211e9, G=81.2e9, rho=7810, eta=-1e-4), r"internal damping, s\) must be >= 0"),
        (lambda: fr.Disk(2, -1.0, 0.1, 0.1), r"Disk mass m \(kg\) must be >= 0"),
        (lambda: fr.Disk(1.5, 1.0, 0.1, 0.1), r"Disk node must be a node number"),
        (lambda: fr.Disk(-1, 1.0, 0.1, 0.1), r"Disk node must be a node number \(an integer >= 0\), got -1"),
        (lambda: fr.Disk.from_geometry(2, 0.05, 0.28, 0.07), r"Disk inner diameter id = 0.28 m must be smaller"),
        (lambda: fr.Disk.from_geometry(2, 0.28, 0.05, -0.07), r"Disk thickness width \(m\) must be > 0"),
        (lambda: fr.Bearing(0, -1e6), r"Bearing kxx \(N/m\) must be >= 0"),
        (lambda: fr.Bearing(0, 1e6, cyy=-5.0), r"Bearing cyy \(N s/m\) must be >= 0"),
        (lambda: fr.Bearing(0, 1e6, kxy=float("inf")), r"Bearing kxy \(N/m\) must be finite"),
        (lambda: fr.rotor([]), r"a rotor needs at least one shaft element"),
        (
            lambda: fr.rotor([fr.ShaftElement(0.25, 0.05)], [fr.Disk(2, 1.0, 0.1, 0.1)]),
            r"disk 0 is at node 2, but the shaft's nodes are 0..1 \(1 elements\)",
        ),
        (lambda: fr.rotor([fr.ShaftElement(0.25, 0.05)], [], [fr.Bearing(5, 1e6)]), r"bearing 0 is at node 5"),
        (lambda: fr.rotor([0.25]), r"shaft_elements\[0\] must be a fe_rotor.ShaftElement"),
        (lambda: fr.uniform_shaft(-1.5, 6, 0.05), r"shaft length \(m\) must be > 0"),
        (lambda: fr.uniform_shaft(1.5, 0, 0.05), r"n_elements must be a positive integer"),
        (lambda: fr.friswell_5_9_1(5), r"n_elements must be a positive multiple of 3"),
        (lambda: fr.friswell_5_9_1().dof(7, "x"), r"node 7 is not on the rotor \(nodes 0..6\)"),
        (lambda: fr.friswell_5_9_1().dof(0, "z"), r"which must be one of"),
        (lambda: fr.friswell_5_9_1().family(defaults={"speed": 1.0}), r"unknown parameter"),
    ],
)
def test_bad_input_raises_invalid_input_error(build, message):
    with pytest.raises(pf.InvalidInputError, match=message):
        build()
