"""The rotating shaft of eq. (e1) (Shieh & Masur): a mass on two springs and two dampers in a rotating frame,

``m u'' + mu1 u' - 2 m Omega v' + (k1 - m Omega^2) u + beta v = 0``,
``m v'' + mu2 v' + 2 m Omega u' + (k2 - m Omega^2) v - beta u = 0``, with ``k2 = k1 + kappa``.

The paper's values: m = 1, k1 = 4. Parameters ``Omega, kappa, mu1, mu2, beta`` (all default 0).
"""

from __future__ import annotations

import numpy as np

import pathfollow as pf

__all__ = ["family"]


def family(m: float = 1.0, k1: float = 4.0) -> pf.QuadraticFamily:
    """The shaft (e1) as a :class:`pathfollow.QuadraticFamily`."""
    if m <= 0 or k1 <= 0:
        raise pf.InvalidInputError(f"need m > 0 and k1 > 0, got m={m}, k1={k1}")
    return pf.QuadraticFamily(
        m * np.eye(2),
        lambda Omega=0.0, mu1=0.0, mu2=0.0: np.array([[mu1, -2 * m * Omega], [2 * m * Omega, mu2]]),
        lambda Omega=0.0, kappa=0.0, beta=0.0: np.array(
            [[k1 - m * Omega**2, beta], [-beta, k1 + kappa - m * Omega**2]]
        ),
    )
