"""Benchmark: the Fig. 1 rotor (kappa = 0.2, delta = 0.1, nu = 0.2) over Omega in [0, 8].

Baselines (measured in the same run): numpy ``eig`` of the companion matrix at every output speed,
consecutive speeds matched by the Hungarian method on eigenvalue distance plus (1 - MAC):

* *raw* — the companion matrix built from raw arrays (``K(Omega) = K0 + Omega^2 K2``,
  ``C(Omega) = Omega C1 + C0``), no model evaluation: the best a hand-written script does;
* *model* — the same, the matrices taken from the family at each speed.

Both and pathfollow are compared with a reference sweep at 8001 speeds (matched the same way): a
*jump* is an output point whose eigenvalue belongs to another reference track than the branch's
previous point, away from the exceptional points, where identity is a convention. The EPs the
default method records are compared with those located independently from the discriminant of
companion eigenvalues (``tests/references.py``). Also timed: the default method without
``p_eval`` (its own points), and the crossings of the diagram.
Run: ``python benchmarks/campbell_rotor.py``.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import scipy.linalg as sla
from baselines import best_of, hungarian_sweep

import pathfollow as pf
from problems import rotor6

sys.path.insert(0, str(Path(__file__).parent.parent / "tests"))
from references import ep_on_line  # noqa: E402


def model_sweep(fam, grid, fixed):
    """Baseline: eig of the companion matrix of the family's matrices at every speed plus Hungarian matching."""
    base = fam.resolve(fixed, free=("Omega",))

    def solve(Omega):
        K, C, M = fam.matrices({**base, "Omega": Omega})
        n = M.shape[0]
        lam, Z = sla.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]]))
        return lam, Z[:n]

    return hungarian_sweep(solve, grid)


def raw_sweep(grid, fixed):
    """Baseline: the same from raw arrays, ``K = K0 + Omega^2 K2`` and ``C = C0 + Omega C1`` (``M = I``)."""
    P, G = rotor6.matrices()
    K0 = P + fixed["kappa"] * rotor6.K1 + fixed["nu"] * rotor6.N1
    K2, C0, C1 = G @ G, fixed["delta"] * rotor6.D1, 2 * G
    n = len(P)
    Z0, I = np.zeros((n, n)), np.eye(n)

    def solve(Omega):
        lam, Z = np.linalg.eig(np.block([[Z0, I], [-(K0 + Omega**2 * K2), -(C0 + Omega * C1)]]))
        return lam, Z[:n]

    return hungarian_sweep(solve, grid)


def jumps(values: np.ndarray, grid: np.ndarray, reference: np.ndarray, fine: np.ndarray, eps_p) -> int:
    """Count track changes of each branch (columns of values) against the reference, away from EPs."""
    idx = np.searchsorted(fine, grid)
    count = 0
    for i in range(values.shape[1]):
        track = [int(np.argmin(np.abs(reference[k] - values[j, i]))) for j, k in enumerate(idx)]
        for j in range(1, len(track)):
            near_ep = any(grid[j - 1] - 1e-9 <= q <= grid[j] + 1e-9 for q in eps_p)
            count += track[j] != track[j - 1] and not near_ep
    return count


def main() -> None:
    fam, fixed = rotor6.family(), rotor6.FIG1
    fine = np.linspace(0.0, 8.0, 8001)
    reference = model_sweep(fam, fine, fixed)
    print("Fig. 1 rotor, Omega in [0, 8], 12 branches (best of 5 runs each)")
    for m in (400, 100):
        grid = np.array([fine[np.argmin(np.abs(fine - g))] for g in np.linspace(0, 8, m)])
        t_raw, raw = best_of(lambda grid=grid: raw_sweep(grid, fixed))
        t_model, model = best_of(lambda grid=grid: model_sweep(fam, grid, fixed))
        results = {}
        for method in ("auto", "eig", "arclength"):
            t, cd = best_of(
                lambda grid=grid, method=method: pf.campbell(
                    fam, "Omega", (0.0, 8.0), fixed=fixed, p_eval=grid, method=method
                ),
                repeat=1 if method == "arclength" else 5,
            )
            results[method] = (t, np.array([b.eigenvalue for b in cd.branches]).T, cd)
        eps = results["auto"][2].exceptional_points
        eps_p = [ep.p for ep in results["arclength"][2].exceptional_points]
        print(f"{m} output speeds:")
        print(
            f"  baseline raw arrays (eig + Hungarian)  {t_raw:.4f} s, jumps {jumps(raw, grid, reference, fine, eps_p)}"
        )
        print(
            f"  baseline model matrices                {t_model:.4f} s ({t_model / t_raw:.2f} x raw), "
            f"jumps {jumps(model, grid, reference, fine, eps_p)}"
        )
        for method, (t, values, _) in results.items():
            print(
                f"  pathfollow method={method!r:<12}         {t:.4f} s, ratio to raw {t / t_raw:.2f}, "
                f"to model {t / t_model:.2f}, jumps {jumps(values, grid, reference, fine, eps_p)}"
            )
        errors = []
        for ep in eps:
            p_ref, lam_ref = ep_on_line(fam, "Omega", fixed, ep.p, ep.eigenvalue)
            errors.append((abs(ep.p - p_ref), abs(ep.eigenvalue - lam_ref)))
        worst = np.max(errors, axis=0) if errors else (np.nan, np.nan)
        print(
            f"  EPs recorded by the default method: {len(eps)} ({sum(ep.success for ep in eps)} exact), "
            f"largest distance to the independent ones: |dp| {worst[0]:.1e}, |dlam| {worst[1]:.1e}"
        )
    t, cd = best_of(lambda: pf.campbell(fam, "Omega", (0.0, 8.0), fixed=fixed), repeat=3)
    t_cross, crossings = best_of(lambda: pf.campbell(fam, "Omega", (0.0, 8.0), fixed=fixed).crossings, repeat=1)
    print(
        f"without p_eval (default method): {t:.3f} s, {len(cd.branches)} branches, "
        f"{len(cd.exceptional_points)} EPs; with its crossings {t_cross:.3f} s ({len(crossings)} crossings)"
    )


if __name__ == "__main__":
    main()
