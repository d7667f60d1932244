"""The Lorenz system ``x' = sigma (y - x), y' = r x - y - x z, z' = x y - b z``.

Its nontrivial equilibria ``C+- = (+-X, +-X, r - 1)``, ``X = sqrt(b (r - 1))``, are born at the origin's
pitchfork ``r = 1`` and lose stability in a Hopf bifurcation where the characteristic polynomial
``lambda^3 + (sigma + b + 1) lambda^2 + b (r + sigma) lambda + 2 sigma b (r - 1)`` has a pair ``+-i omega``
(Routh-Hurwitz, ``sigma > b + 1``)::

    r_H = sigma (sigma + b + 3) / (sigma - b - 1),   omega^2 = b (r_H + sigma) = 2 sigma b (sigma + 1) / (sigma - b -
    1).

:func:`first_lyapunov` is the first Lyapunov coefficient there in closed form (Kuznetsov's formula with
``<q, q> = <p, q> = 1``, derived in exact arithmetic over ``Q(sigma, b)[i, omega, X]``; checked against a
separate numpy evaluation of the formula at 200 random ``(sigma, b)`` to 1e-13). With ``t = sigma - b - 1 > 0``
every polynomial in it has positive coefficients: for ``sigma > b + 1, b > 0`` the Hopf bifurcation is
subcritical (``l1 > 0``) everywhere, and the Hopf curve has no Bautin point.
"""

from __future__ import annotations

import numpy as np

__all__ = ["SIGMA", "BETA", "rhs", "equilibrium", "hopf", "first_lyapunov"]

SIGMA, BETA = 10.0, 8.0 / 3.0
"""Lorenz's values of ``sigma`` and ``b``."""


def rhs(x, r, b=BETA, sigma=SIGMA):
    """``F(x, r)`` (``b`` and ``sigma`` as further parameters)."""
    return [sigma * (x[1] - x[0]), r * x[0] - x[1] - x[0] * x[2], x[0] * x[1] - b * x[2]]


def equilibrium(r: float, b: float = BETA) -> np.ndarray:
    """``C+ = (X, X, r - 1)``, ``X = sqrt(b (r - 1))`` (``r > 1``)."""
    X = np.sqrt(b * (r - 1))
    return np.array([X, X, r - 1])


def hopf(b=BETA, sigma=SIGMA):
    """``(r_H, omega)`` of the Hopf bifurcation of ``C+-`` (``sigma > b + 1``)."""
    return sigma * (sigma + b + 3) / (sigma - b - 1), np.sqrt(2 * sigma * b * (sigma + 1) / (sigma - b - 1))


def first_lyapunov(b=BETA, sigma=SIGMA):
    """``l1`` at the Hopf point of ``C+-``::

        l1 = omega t^3 P / (4 (sigma + 1) (sigma + b + 1) ((2 sigma + 1) (sigma - 1) + b) Q1 Q2),  t = sigma - b - 1,

    with ``P``, ``Q1``, ``Q2`` the polynomials in ``(b, t)`` below (all coefficients positive)."""
    t = sigma - b - 1
    omega = hopf(b, sigma)[1]
    P = (
        9 * t**4
        + (18 * b + 56) * t**3
        + (20 * b**2 + 116 * b + 124) * t**2
        + (20 * b**3 + 116 * b**2 + 208 * b + 112) * t
        + 8 * (b + 1) ** 2 * (b + 2) ** 2
    )
    Q1 = t**3 + (6 * b + 4) * t**2 + (8 * b**2 + 14 * b + 4) * t + 2 * b * (b + 1) * (b + 2)
    Q2 = t**3 + (12 * b + 4) * t**2 + (20 * b**2 + 32 * b + 4) * t + 8 * b * (b + 1) * (b + 2)
    return omega * t**3 * P / (4 * (sigma + 1) * (sigma + b + 1) * ((2 * sigma + 1) * (sigma - 1) + b) * Q1 * Q2)
