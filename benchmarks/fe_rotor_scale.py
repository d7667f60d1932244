"""Benchmark: the 10 lowest modes of a 20,000-DOF finite-element rotor over 100 speeds, and its EPs.

The rotor (:func:`problems.fe_rotor.scale_rotor`, SI units): a 6 m steel shaft of 200 mm diameter on 4,999 Timoshenko
elements (20,000 DOF), four disks of 0.8-1.1 m, three bearings of 500 MN/m damped by 200 kN s/m, with
bearing asymmetry ``asym = 0.7`` (``kyy = 0.7 kxx``: every doublet splits); 100 speeds over 0-1200 rad/s
(11,460 rev/min), over which the first mode's forward whirl and the second's backward whirl veer near
1,030-1,060 rad/s (on isotropic undamped bearings they cross there).

Measured in one run, on the same matrices (pathfollow and ARPACK each the faster of two runs):

* pathfollow: ``pf.campbell(family, "Omega", span, p_eval=speeds, n_modes=10)``, its default method.
* baseline: ARPACK (``scipy.sparse.linalg.eigs``) shift-invert at every speed on the companion form, the
  operator applied through a sparse LU of the ``n x n`` quadratic ``L(sigma)`` (SuperLU), the shift at the
  middle of the previous speed's branches, ``k`` the fewest that reach 20% past the farthest of them (grown
  by 4 when they do not), warm-started from them; consecutive speeds matched by the Hungarian method on
  ``|dlam| / |lam| + 1 - MAC``. Raw matrices, no pathfollow code.
* identity: each branch of both against an independent fine sweep (the baseline's solver at ``FINE`` times
  more speeds, matched the same way): an error is an output point whose eigenvalue is not that of the
  branch's own fine track.
* memory: the ``tracemalloc`` peak of pathfollow's run at two sizes, against the matrices' nnz and the
  output (the branches' eigenvectors, ``modes x speeds x n`` complex numbers).
* EPs: those the diagram records on its path, then the EPs in the (Omega, asym) plane unfolding from the
  DP of the isotropic undamped rotor at the veering: ``pf.find_eps`` (the base diagram and the DP included;
  ``verify=False``, then the default ``verify=True``: each EP's parent DP checked by continuing it in the
  perturbation's amplitude) and ``pf.locate_ep`` from each first-order prediction (a sparse family: Newton on the
  doubly bordered system of :mod:`pathfollow.borderedep`, one LU of size n + 2 a step), seconds per EP;
  each EP verified by its residual and geometric gap (defective), and independently by ARPACK at its
  parameters (the two eigenvalues nearest it split symmetrically about it, by the square root of the
  rounding, and their mean is it). At 2,000 DOF and at the full size.
* ROSS (where ``ross`` imports): ``run_campbell`` against pathfollow on the same geometry as a ROSS rotor of
  300 elements (1,806 DOF, six per node), ``from_ross`` of it, at the same speeds (``--ross-speeds`` of them,
  10 by default: ROSS takes some 20 s per speed); frequencies compared.

* arclength (``--arclength``): ``method="arclength"`` on the same rotor and speeds, its time and the peak of
  the process's memory (peak RSS), its identity errors against the fine sweep. Its eigenpair Jacobian is solved from
  one ``n x n`` LU of ``L`` (:mod:`pathfollow.eigenjacobian`); an LU of the real-ified bordered matrix
  outgrew 24 GB here.

Run: ``python benchmarks/fe_rotor_scale.py`` (``--quick``: 2,000 DOF and 40 speeds); the ROSS part with
``PYTHONPATH=. /work/venv-ross/bin/python benchmarks/fe_rotor_scale.py`` or wherever ROSS is installed.
"""

from __future__ import annotations

import argparse
import resource
import sys
import time
import tracemalloc

import numpy as np
import scipy.sparse.linalg as spla
from baselines import best_of
from scipy.optimize import linear_sum_assignment

import pathfollow as pf
from problems import fe_rotor as fr

LENGTH, DIAMETER = 6.0, 0.2
K_BEARING, C_BEARING = 5e8, 2e5
FIXED = {"asym": 0.7}
END = 1200.0
N_MODES = 10
FINE = 4


# ---------------------------------------------------------------------------------------------- baseline
def arpack_at(rotor, Omega: float, sigma: complex, k: int, v0=None, fixed=FIXED):
    """The ``k`` eigenpairs of the rotor at ``Omega`` (and ``fixed``) nearest ``sigma``: ARPACK shift-invert on
    the companion form ``z = (u, lam u)``, ``(A - sigma B)^-1 B`` applied by one LU of
    ``L(sigma) = sigma^2 M + sigma C + K``."""
    M, C, K = (A.astype(complex) for A in rotor.matrices(Omega, **fixed))
    n = M.shape[0]
    lu = spla.splu((sigma**2 * M + sigma * C + K).tocsc())
    CM = C + sigma * M

    def apply(z):
        x, y = z[:n], z[n:]
        u = -lu.solve(M @ y + CM @ x)
        return np.concatenate([u, x + sigma * u])

    op = spla.LinearOperator((2 * n, 2 * n), matvec=apply, dtype=complex)
    theta, Z = spla.eigs(op, k=k, v0=v0)
    U = Z[:n]
    return sigma + 1 / theta, U / np.linalg.norm(U, axis=0)


def lowest_modes(rotor, Omega: float, count: int):
    """The ``count`` lowest positive frequencies' eigenpairs (ARPACK near a small negative shift)."""
    lam, U = arpack_at(rotor, Omega, -1.0, 2 * count + 6)
    order = np.argsort(lam.imag)
    order = order[lam.imag[order] > 1e-6 * np.abs(lam).max()][:count]
    return lam[order], U[:, order]


def arpack_sweep(rotor, speeds, start):
    """The baseline: eigenvalues ``(len(speeds), modes)`` tracked from ``start = (lam, U)`` at ``speeds[0]``."""
    lam, U = start
    tracks, k = [lam], len(lam) + 4
    for Omega in speeds[1:]:
        sigma = 1j * (lam.imag.min() + lam.imag.max()) / 2
        reach = 1.2 * np.abs(lam - sigma).max()  # the branches move less than 20% of that in a step
        while True:
            new, V = arpack_at(rotor, Omega, sigma, k, v0=np.concatenate([U, (lam * U)]).sum(axis=1))
            if np.abs(new - sigma).max() >= reach:  # the k computed reach past every branch
                break
            k += 4
        cost = np.abs(lam[:, None] - new[None, :]) / np.abs(lam)[:, None] + 1 - np.abs(U.conj().T @ V) ** 2
        cols = linear_sum_assignment(cost)[1]
        lam, U = new[cols], V[:, cols]
        tracks.append(lam)
    return np.array(tracks)


def identity_errors(values: np.ndarray, fine: np.ndarray, stride: int) -> int:
    """Output points (rows: speeds, columns: branches) whose eigenvalue is not their branch's own fine track
    (the fine track nearest at the first speed), to a relative 1e-6."""
    at = fine[::stride]
    own = [int(np.argmin(np.abs(at[0] - values[0, i]))) for i in range(values.shape[1])]
    return int(np.sum(np.abs(values - at[:, own]) > 1e-6 * np.abs(values)))


# ---------------------------------------------------------------------------------------------- pathfollow
def pathfollow_run(family, speeds):
    return pf.campbell(family, "Omega", (speeds[0], speeds[-1]), fixed=FIXED, p_eval=speeds, n_modes=N_MODES)


def peak_memory(family, speeds) -> float:
    """tracemalloc's peak (bytes) of a pathfollow run."""
    tracemalloc.start()
    pathfollow_run(family, speeds)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    return peak


def memory_report(n_elements: int, speeds) -> None:
    print("memory (tracemalloc peak of pathfollow's run):")
    for m in (n_elements // 4, n_elements):
        rotor = fr.scale_rotor(m)
        nnz = sum(A.nnz for A in rotor.matrices(0.0, **FIXED))
        output = 16 * N_MODES * len(speeds) * rotor.ndof
        peak = peak_memory(rotor.family(), speeds)
        print(
            f"  {rotor.ndof:6d} DOF, nnz {nnz:8d}: peak {peak / 1e6:7.1f} MB, of which the output "
            f"{output / 1e6:6.1f} MB; (peak - output) / nnz = {(peak - output) / nnz:6.0f} bytes"
        )


def arclength_report(family, speeds, fine) -> None:
    """``method="arclength"`` on the same rotor and speeds: time, the process's peak RSS after it, identity
    against the fine sweep."""
    t0 = time.perf_counter()
    cd = pf.campbell(
        family, "Omega", (speeds[0], speeds[-1]), fixed=FIXED, p_eval=speeds, n_modes=N_MODES, method="arclength"
    )
    elapsed = time.perf_counter() - t0
    values = np.array([br.eigenvalue for br in cd.branches]).T
    complete = sum(br.status == "completed" for br in cd.branches)
    print(
        f"method='arclength': {elapsed:.1f} s, {complete} of {len(cd.branches)} branches complete, identity errors "
        f"against the fine sweep {identity_errors(values, fine, FINE)} (of {values.size}); the process's peak RSS "
        f"so far {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6:.2f} GB"
    )


# ---------------------------------------------------------------------------------------------- EPs
def ep_report(rotor) -> None:
    """EPs in the (Omega, asym) plane unfolding from the isotropic undamped rotor's DP near 1,030-1,060 rad/s."""
    family = rotor.family()
    window = {"Omega": (1000.0, 1100.0), "frequency": (200.0, 260.0)}
    t0 = time.perf_counter()
    options = dict(
        base={"asym": 1.0, "damping": 0.0}, verify=False, progress=False, n_modes=4, p_eval=np.linspace(1000, 1100, 11)
    )
    search = pf.find_eps(family, ("Omega", "asym"), {"damping": 1.0}, window, **options)
    t_search = time.perf_counter() - t0
    print(
        f"EPs in the (Omega, asym) plane at {rotor.ndof} DOF: find_eps {t_search:.2f} s for {len(search)} EP(s) "
        f"({t_search / max(len(search), 1):.2f} s/EP, base diagram and DP included): {search.message}"
    )
    t0 = time.perf_counter()
    checked = pf.find_eps(family, ("Omega", "asym"), {"damping": 1.0}, window, **{**options, "verify": True})
    t_checked = time.perf_counter() - t0
    print(
        f"  find_eps(verify=True), the default: {t_checked:.2f} s ({t_checked / max(len(checked), 1):.2f} s/EP): "
        f"{checked.message}"
    )
    for dp in search.diabolical_points:
        for guess in dp.predictions:
            t0 = time.perf_counter()
            ep = pf.locate_ep(family, guess, ("Omega", "asym"), {"damping": 1.0})
            elapsed = time.perf_counter() - t0
            print(
                f"  locate_ep from the first-order guess: {elapsed:.2f} s/EP: Omega = {ep.params['Omega']:.4f}, "
                f"asym = {ep.params['asym']:.6f}, lambda = {ep.eigenvalue:.6f}, {ep.status}, residual "
                f"{ep.residual:.1e}, defective {ep.defective} (gap {ep.geometric_gap:.1e}); "
                f"ARPACK there: {arpack_check(rotor, ep)}"
            )


def arpack_check(rotor, ep) -> str:
    """The two eigenvalues nearest the EP by ARPACK at its parameters: at an EP they split symmetrically about
    it (by the square root of the rounding), so their distances to it are equal and their mean is it."""
    fixed = {k: ep.params[k] for k in ("asym", "damping", "kc")}
    lam, _ = arpack_at(rotor, ep.params["Omega"], ep.eigenvalue + 1e-3j, 4, fixed=fixed)
    pair = lam[np.argsort(np.abs(lam - ep.eigenvalue))[:2]]
    near = np.abs(pair - ep.eigenvalue) / abs(ep.eigenvalue)
    mean = abs(pair.mean() - ep.eigenvalue) / abs(ep.eigenvalue)
    return f"the two nearest at {near[0]:.1e}, {near[1]:.1e} (relative), their mean at {mean:.1e}"


# ---------------------------------------------------------------------------------------------- ROSS
def ross_report(speeds, n_elements: int = 300) -> None:
    """ROSS's run_campbell and pathfollow on one ROSS rotor of the benchmark's geometry, at ``speeds``."""
    try:
        import ross as rs
    except ImportError:
        print("ROSS: skipped (ross is not importable here; pip install 'pathfollow[ross]')")
        return
    from pathfollow.interop.ross import from_ross

    steel = rs.materials.steel
    node = lambda z: int(round(z / LENGTH * n_elements))
    shaft = [
        rs.ShaftElement(
            LENGTH / n_elements,
            idl=0.0,
            odl=DIAMETER,
            material=steel,
            shear_effects=True,
            rotary_inertia=True,
            gyroscopic=True,
        )
        for _ in range(n_elements)
    ]
    disks = [
        rs.DiskElement.from_geometry(n=node(z), material=steel, width=w, i_d=DIAMETER, o_d=od)
        for z, od, w in fr.SCALE_DISKS
    ]
    bearings = [
        rs.BearingElement(node(z), kxx=K_BEARING, kyy=FIXED["asym"] * K_BEARING, cxx=C_BEARING)
        for z in fr.SCALE_BEARINGS
    ]
    rotor = rs.Rotor(shaft, disks, bearings)
    t_ross, camp = best_of(lambda: rotor.run_campbell(speeds, frequencies=N_MODES), repeat=1)
    family = from_ross(rotor, sparse=True)
    t_pf, cd = best_of(
        lambda: pf.campbell(family, "Omega", (speeds[0], speeds[-1]), p_eval=speeds, n_modes=N_MODES), repeat=1
    )
    complete = sum(br.status == "completed" for br in cd.branches)
    ours = np.sort(np.array([br.eigenvalue.imag for br in cd.branches]).T, axis=1)
    theirs = np.sort(camp.wd, axis=1)
    common = min(ours.shape[1], theirs.shape[1])
    diff = np.max(np.abs(ours[:, :common] - theirs[:, :common]) / theirs[:, :common])
    print(
        f"ROSS run_campbell, {n_elements} elements ({rotor.ndof} DOF), {len(speeds)} speeds: {t_ross:.2f} s; "
        f"pathfollow {t_pf:.2f} s: {t_ross / t_pf:.0f}x faster, {complete} of {len(cd.branches)} branches "
        f"complete; sorted frequencies agree to {diff:.1e} (relative)"
    )


# ---------------------------------------------------------------------------------------------- main
def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="2,000 DOF and 40 speeds")
    parser.add_argument(
        "--ross-speeds",
        type=int,
        default=10,
        help="how many of the speeds ROSS runs at (default 10: it takes some 20 s per speed)",
    )
    parser.add_argument("--arclength", action="store_true", help="time method='arclength' too (minutes at 20,000 DOF)")
    args = parser.parse_args()
    quick = args.quick
    sys.stdout.reconfigure(line_buffering=True)  # each result as it comes: the full run takes minutes
    n_elements, n_speeds = (499, 40) if quick else (4999, 100)
    speeds = np.linspace(0.0, END, n_speeds)
    rotor = fr.scale_rotor(n_elements)
    family = rotor.family()
    nnz = sum(A.nnz for A in rotor.matrices(0.0, **FIXED))
    print(
        f"FE rotor: {rotor.ndof} DOF (nnz {nnz}), {N_MODES} lowest modes, {n_speeds} speeds over 0-{END:g} rad/s, "
        f"asym = {FIXED['asym']}"
    )
    # (each the faster of two runs: a single run of either reads 10-25% slow now and then on these machines)
    t_pf, cd = best_of(lambda: pathfollow_run(family, speeds), repeat=2)
    values = np.array([br.eigenvalue for br in cd.branches]).T
    complete = sum(br.status == "completed" for br in cd.branches)
    t_base, base = best_of(lambda: arpack_sweep(rotor, speeds, lowest_modes(rotor, 0.0, N_MODES)), repeat=2)
    fine_speeds = np.linspace(0.0, END, FINE * (n_speeds - 1) + 1)
    fine = arpack_sweep(rotor, fine_speeds, lowest_modes(rotor, 0.0, N_MODES))
    agree = np.max(np.abs(np.sort_complex(values) - np.sort_complex(base)) / np.abs(base))
    print(f"pathfollow (default method): {t_pf:.2f} s, {complete} of {len(cd.branches)} branches complete")
    print(f"baseline ARPACK shift-invert + Hungarian/MAC: {t_base:.2f} s; ratio {t_base / t_pf:.1f}x (target >= 5x)")
    print(
        f"identity errors against a fine sweep ({len(fine_speeds)} speeds): pathfollow "
        f"{identity_errors(values, fine, FINE)}, baseline {identity_errors(base, fine, FINE)} "
        f"(of {values.size}); pathfollow vs baseline eigenvalues (sorted) agree to {agree:.1e}"
    )
    print(
        f"EPs recorded on the path: {len(cd.exceptional_points)} (a damped real family: EPs are codimension 2, "
        f"isolated points of the (Omega, asym) plane)"
    )
    if args.arclength:
        arclength_report(family, speeds, fine)
    memory_report(n_elements, speeds)
    for m in sorted({499, n_elements}):
        ep_report(fr.scale_rotor(m))
    ross_report(speeds[np.round(np.linspace(0, n_speeds - 1, min(args.ross_speeds, n_speeds))).astype(int)])


if __name__ == "__main__":
    main()
