"""The catalytic oscillator of MatCont's tutorial (CO oxidation on platinum, Bykov-Yablonskii-Kim)::

    x' = 2 q1 z^2 - 2 q5 x^2 - q3 x y,   y' = q2 z - q6 y - q3 x y,   s' = q4 z - k q4 s,   z = 1 - x - y - s,

with ``q1 = 2.5, q3 = 10, q4 = 0.0675, q5 = 1, q6 = 0.1``; ``q2`` and ``k`` are the free parameters.

References the code does not produce:

* :data:`MATCONT_EQUILIBRIA`: the special points of the equilibrium curve in ``q2`` at ``k = 0.4`` as printed in the
  MatCont manual ("Example: a catalytic oscillator", Dhooge, Govaerts, Kuznetsov et al., MatCont/CL_MatCont
  manual, section on the continuation of equilibria; ``testequilcataloscill``), to 6 digits. MatCont's "First
  Lyapunov coefficient" there is ``Re c1 = omega l1`` in pathfollow's normalisation.
* :data:`CODIM2`: the cusp, the two Bogdanov-Takens and the two generalised-Hopf (Bautin) points in ``(q2, k)``
  of the same manual (fold and Hopf continuations), solved independently at 40 digits (mpmath, exact
  symbolic derivatives) in ``tests/test_codim2.py``, where they are matched to 1e-8.
"""

from __future__ import annotations

__all__ = ["Q1", "Q3", "Q4", "Q5", "Q6", "rhs", "X0", "Q2_0", "K0", "MATCONT_EQUILIBRIA", "CODIM2"]

Q1, Q3, Q4, Q5, Q6 = 2.5, 10.0, 0.0675, 1.0, 0.1

X0, Q2_0, K0 = [0.001137, 0.891483, 0.062345], 2.204678, 0.4
"""The manual's starting point: ``(x, y, s)`` near an equilibrium at ``q2 = 2.204678``, ``k = 0.4``."""

MATCONT_EQUILIBRIA = [  # (label, q2, the printed coefficient), in the order met from q2 = 2.204678 downwards
    ("H", 1.051558, 1.070259e01),  # First Lyapunov coefficient (Re c1 = omega l1)
    ("LP", 1.042049, -1.166509e-01),  # a
    ("LP", 1.052200, 1.346534e-01),
    ("H", 1.040991, 4.332247e00),
]

CODIM2 = {  # (q2, k) and normal-form data; 40-digit values (tests/test_codim2.py), MatCont prints 6 digits
    "cusp": [(1.00640832967832, 0.355991273208677, {"c": 0.362788656889451})],
    "bogdanov_takens": [
        (1.16119870882174, 0.722339072522229, {"a": 0.0482256452, "b": 1.9376325696}),
        (1.41762763760065, 0.971397573485313, {"a": 0.0837844414, "b": 2.1362799251}),
    ],
    "bautin": [
        (0.891318980774319, 0.232487354203037, {"frequency": 0.0033241496642681**0.5}),
        (0.924255015218579, 0.305879267477929, {"frequency": 0.00351230600903791**0.5}),
    ],
}


def rhs(X, q2, k=K0):
    """``F(X, q2, k)`` with ``X = (x, y, s)``."""
    x, y, s = X[0], X[1], X[2]
    z = 1 - x - y - s
    return [2 * Q1 * z**2 - 2 * Q5 * x**2 - Q3 * x * y, q2 * z - Q6 * y - Q3 * x * y, Q4 * (z - k * s)]
