"""Benchmark: time to locate one EP by Newton from its first-order guess, as a multiple of one LU
factorisation of the extended (Jordan-chain) Jacobian measured in the same run.

Cases: the rotor (i1) at small perturbation (delta = 0.01, nu = 0.02), the EPs of every definite
crossing of Fig. 1's unperturbed mesh in Omega in [0, 2]; and the sparse finite-difference string
``string.fd_family(N)`` (d = 0.1) at a few thousand nodes, from the first-order EP (s16), (s18).
Run: ``python benchmarks/exceptional_points.py``.
"""

from __future__ import annotations

import time

import numpy as np

import pathfollow as pf
from pathfollow.jordan import JordanSystem
from pathfollow.linalg import Factorization
from problems import rotor6, string


def best_of(f, repeat: int = 5) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return min(times)


def one_factorisation(fam, ep) -> float:
    """Time of one LU of the Jordan-chain Jacobian at the EP."""
    system = JordanSystem(fam, len(ep.free) == 1)
    x = np.r_[system.pack(ep.eigenvector, ep.generalized_eigenvector, ep.eigenvalue), [ep.params[k] for k in ep.free]]
    c = ep.eigenvector / np.vdot(ep.eigenvector, ep.eigenvector)
    _, Jw, Jp = system.evaluate(x, ep.params, c, ep.free)
    import scipy.sparse as sp

    J = sp.hstack([Jw, sp.csc_matrix(Jp)], format="csc") if sp.issparse(Jw) else np.hstack([Jw, Jp])
    return best_of(lambda: Factorization(J), 20)


def rotor() -> None:
    fam = rotor6.family()
    fixed = {"delta": 0.01, "nu": 0.02}
    guesses = []
    for dp in pf.find_eps(
        fam, ("Omega", "kappa"), fixed, {"Omega": (0.0, 2.0), "frequency": (0.0, 8.0)}, verify=False
    ).diabolical_points:
        guesses += dp.predictions
    pf.locate_ep(fam, guesses[0], ("Omega", "kappa"), fixed)  # builds (and caches) the CasADi function
    times, iterations, failed = [], [], []
    for g in guesses:
        ep = pf.locate_ep(fam, g, ("Omega", "kappa"), fixed)
        if not ep.success:  # a prediction far from the DP (nearly vanishing coupling): find_eps continues from the DP
            failed.append(g)
            continue
        times.append(best_of(lambda g=g: pf.locate_ep(fam, g, ("Omega", "kappa"), fixed)))
        iterations.append(ep.iterations)
        good = ep
    lu = one_factorisation(fam, good)
    print(
        f"rotor (n = 6, extended system {4 * 6 + 4} x {4 * 6 + 4}): {len(times)} of {len(guesses)} predicted EPs "
        f"located by Newton, iterations {iterations}"
    )
    for g in failed:
        print(
            f"  not from its first-order guess (Omega = {g['Omega']:.4f}, kappa = {g['kappa']:.4f}): needs the homotopy"
        )
    print(
        f"  time per EP {np.mean(times) * 1e3:.2f} ms = {np.mean(times) / lu:.0f} x one factorisation "
        f"({lu * 1e6:.1f} us)"
    )


def sparse_string(sizes=(1000, 2000, 4000)) -> None:
    d = 0.1
    (Omega, k), _ = sorted(string.exceptional_points(1, 2, 1, d))
    exact = pf.locate_ep(string.family(), {"Omega": Omega, "k": k, "lambda": 4j / 3}, ("Omega", "k"), {"d": d})
    guess = {"Omega": Omega, "k": k, "lambda": string.ep_eigenvalues(1, 2, d)[1]}  # first order: eqs. (s16), (s18)
    for N in sizes:
        fam = string.fd_family(N)
        t = best_of(lambda fam=fam: pf.locate_ep(fam, guess, ("Omega", "k"), {"d": d}), 3)
        ep = pf.locate_ep(fam, guess, ("Omega", "k"), {"d": d})
        assert ep.success, ep
        lu = one_factorisation(fam, ep)
        print(
            f"string fd_family({N}) (extended system {4 * N + 4} x {4 * N + 4}, sparse): {ep.iterations} Newton "
            "iterations, "
            f"time per EP {t * 1e3:.0f} ms = {t / lu:.1f} x one factorisation ({lu * 1e3:.1f} ms); "
            f"|Omega - exact| = {abs(ep.params['Omega'] - exact.params['Omega']):.1e}"
        )


if __name__ == "__main__":
    rotor()
    sparse_string()
