"""Benchmark: the Hopf curve of the 1-D reaction-diffusion Brusselator (``N`` nodes, ``2 N`` unknowns, sparse)
in ``(B, A)``, ``A`` in ``[1, 1.5]``.

pathfollow: the first Hopf point on the branch in ``B`` at ``A = 1`` (``continuation`` with
``stability=True``), then ``track_hopf`` in ``A`` (pseudo-arclength on the minimally augmented system,
with the codimension-two test functions evaluated at every point: eigenvalues near ``0`` and ``i omega``,
``l1``). Printed: accepted points, LUs per accepted point by kind (``M`` per Newton step, the Jacobian's
GMRES preconditioner, the test functions), time (best of 3), and the largest error against the exact
discrete Hopf curve ``B_H(A) = 1 + A^2 - (d1 + d2) mu_1`` (``problems.brusselator.hopf_reaction_diffusion``).

Baseline, measured in the same run: at each ``A`` of the curve after the start (the Hopf point at ``A = 1``
is given to both; there the standard shift would sit on the eigenvalue), the Hopf point re-located by bisection in
``B`` on the sign of the rightmost real part of the eigenvalues -- scipy's ``eigs(J, k=6, sigma=1j*omega)``,
the standard shift-invert call near the last frequency (``J`` made complex: for a real matrix and a
complex shift ``eigs`` iterates on the real part of the inverse, and the rightmost value it returned was
a real one, far from the pair) -- to the accuracy the curve reached (its largest
error), from a bracket around the value extrapolated from the previous two points (widened until the
sign changes). Each bisection value needs the equilibrium: Newton (sparse LU, the same CasADi Jacobian)
from the nearest equilibrium computed before; the time spent in ``eigs`` alone is printed too (the
homogeneous equilibrium is known in closed form here, so that is the baseline's floor). The baseline
locates the Hopf points only (no test functions). Everything runs on one BLAS thread (``track_hopf`` does;
the branch and the baseline are limited here: on this 2-core machine a second thread made ARPACK 2-5 x
slower, and the branch's time varied from 0.6 to 19 s).
Run: ``python benchmarks/hopf_curve_rd.py [N]`` (default 1000: 2000 unknowns).
"""

from __future__ import annotations

import sys
import time

import numpy as np
import scipy.sparse.linalg as spla
from baselines import best_of
from threadpoolctl import threadpool_limits

import pathfollow as pf
from pathfollow.derivatives import Derivatives
from pathfollow.linalg import Factorization
from problems import brusselator


def bisection_baseline(F, n: int, A_values, x0, B0: float, omega0: float, tol: float):
    """Hopf points ``(B, omega)`` at each ``A`` by bisection on the rightmost real part of ``eigs``'s eigenvalues
    near ``i omega``; the counts of ``eigs`` calls and Newton iterations and the time in ``eigs``."""
    derivs = Derivatives(F, n, 2)
    v0 = np.cos(np.arange(1, n + 1)).astype(complex)  # (a fixed start: runs repeat exactly)
    stats = {"eigs": 0, "newton": 0, "eigs_time": 0.0}
    known = [(B0, x0)]  # equilibria computed so far, (B, x), for Newton's starts

    def equilibrium(B: float, A: float) -> np.ndarray:
        x = min(known, key=lambda item: abs(item[0] - B))[1].copy()
        P = np.array([B, A])
        previous = np.inf
        for _ in range(20):  # to rounding: until the correction stops shrinking
            r, J, _ = derivs.linearization(x, P)
            dx = spla.splu(J.tocsc()).solve(-r)
            stats["newton"] += 1
            size = np.max(np.abs(dx))
            if size >= previous:
                break
            x += dx
            if size <= 1e-14 * (1 + np.max(np.abs(x))):
                break
            previous = size
        known.append((B, x))
        return x

    def rightmost(B: float, A: float, omega: float) -> tuple[float, float]:
        x = equilibrium(B, A)
        J = derivs.linearization(x, np.array([B, A]))[1]
        t0 = time.perf_counter()
        lam = spla.eigs(J.astype(complex), k=6, sigma=1j * omega, return_eigenvectors=False, v0=v0)
        stats["eigs_time"] += time.perf_counter() - t0
        stats["eigs"] += 1
        k = int(np.argmax(lam.real))
        return float(lam[k].real), abs(float(lam[k].imag))

    found = []
    B_prev, omega = B0, omega0
    for j, A in enumerate(A_values):
        guess = B_prev if j < 2 else 2 * found[-1][0] - found[-2][0]
        width = 1e-2 if j < 2 else max(1e-6, 2 * abs(found[-1][0] - found[-2][0]))
        lo, hi = guess - width, guess + width
        f_lo, f_hi = rightmost(lo, A, omega)[0], rightmost(hi, A, omega)[0]
        while f_lo * f_hi > 0:  # widen until the rightmost real part changes sign
            width *= 2
            lo, hi = guess - width, guess + width
            f_lo, f_hi = rightmost(lo, A, omega)[0], rightmost(hi, A, omega)[0]
        while (hi - lo) / 2 > tol:
            mid = 0.5 * (lo + hi)
            f_mid, w_mid = rightmost(mid, A, omega)
            if f_mid * f_lo > 0:
                lo, f_lo = mid, f_mid
            else:
                hi, f_hi = mid, f_mid
            omega = w_mid
        B_prev = 0.5 * (lo + hi)
        found.append((B_prev, omega))
    return np.array(found), stats


def main(N: int = 1000) -> None:
    n = 2 * N
    F = brusselator.reaction_diffusion(N)
    x_start = np.tile([1.0, 2.0], N)
    with threadpool_limits(limits=1, user_api="blas"):
        t_branch, br = best_of(
            lambda: pf.continuation(F, x_start, 2.0, (2.0, 2.3), stability=True, ds=0.1, ds_max=0.2, progress=False),
            repeat=1,
        )
    h = br.points("hopf")[0]
    B1, omega1 = brusselator.hopf_reaction_diffusion(N, 1.0)

    def curve():
        return pf.track_hopf(F, h, (1.0, 1.5), q0=1.0, ds=0.05, ds_max=0.1, progress=False)

    t_curve, hc = best_of(curve, repeat=3)
    reference = np.array([brusselator.hopf_reaction_diffusion(N, A) for A in hc.q])
    err_B, err_omega = np.max(np.abs(hc.p - reference[:, 0])), np.max(np.abs(hc.omega - reference[:, 1]))
    s = hc.branch.stats
    steps = s["steps"]

    tol = max(err_B, 1e-13)
    made = Factorization.made
    A_base = hc.q[1:]  # (the first point is the start, given to both)
    with threadpool_limits(limits=1, user_api="blas"):
        t_base, (base, bstats) = best_of(lambda: bisection_baseline(F, n, A_base, h.x, h.p, h.frequency, tol), repeat=1)
    assert Factorization.made == made  # (the baseline's LUs are scipy's own)
    base_err = np.max(np.abs(base[:, 0] - reference[1:, 0]))

    print(f"Brusselator reaction-diffusion, N = {N} nodes: {n} unknowns (sparse), Hopf curve in (B, A), A in [1, 1.5]")
    print(
        f"first Hopf point on the branch in B at A = 1: B = {h.p:.12f} (exact {B1:.12f}), omega = {h.frequency:.12f} "
        f"(exact {omega1:.12f}); branch {t_branch:.2f} s"
    )
    print(
        f"track_hopf: {hc.status}, {len(hc)} points ({steps} accepted steps, {s['rejected_steps']} rejected), "
        f"{t_curve:.3f} s (best of 3), {t_curve / steps * 1e3:.0f} ms per accepted point"
    )
    print(
        f"  max error against B_H(A): |B| {err_B:.1e}, |omega| {err_omega:.1e}; codimension-two points: "
        f"{len(hc.special_points)} (none exist there)"
    )
    print(
        f"  Newton iterations per accepted step {np.mean(hc.branch.newton_iterations[1:]):.2f}; "
        f"residual evaluations {s['residuals']}"
    )
    print(
        f"  LUs per accepted point: {s['factorizations'] / steps:.2f} in all = "
        f"{s['factorizations_bordered'] / steps:.2f} of M (one per Newton step and predictor, end location "
        f"included) + {s['factorizations_jacobian'] / steps:.2f} of the Jacobian (GMRES preconditioner) + "
        f"{s['factorizations_tests'] / steps:.2f} for the test functions (eigenvalues, l1)"
    )
    print(f"  GMRES iterations per Jacobian solve {s['gmres_iterations'] / s['jacobians']:.1f}")
    m = len(A_base)
    print(
        f"baseline (bisection in B on the rightmost Re of eigs near i omega, to {tol:.1e}) at the curve's {m} "
        f"values of A after the start: {t_base:.3f} s, {t_base / m * 1e3:.0f} ms per point; {bstats['eigs']} eigs "
        f"calls ({bstats['eigs'] / m:.1f} per point, {bstats['eigs_time']:.3f} s), {bstats['newton']} Newton "
        f"iterations; max error |B| {base_err:.1e}"
    )
    print(
        f"time ratio baseline / track_hopf: {t_base / t_curve:.1f} (eigs calls alone: "
        f"{bstats['eigs_time'] / t_curve:.1f})"
    )


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000)
