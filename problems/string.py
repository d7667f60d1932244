"""The rotating circular string passing through an eyelet, eqs. (s4)-(s5):

``lam^2 u + 2 Omega lam u' - (1 - Omega^2) u'' = 0`` on ``(0, 2 pi)``,
``u(0) = u(2 pi)``, ``u'(0) - u'(2 pi) = ((lam d + k) u(0) + mu u'(0)) / (1 - Omega^2)``.

The general solution is ``u = A exp(r1 phi) + B exp(r2 phi)`` with ``r1 = lam / (1 - Omega)``
and ``r2 = -lam / (1 + Omega)``, so the eigenvalues are exactly the roots of the 2 x 2
characteristic determinant :func:`characteristic_matrix` (no discretisation error);
:func:`family` is that problem as a :class:`pathfollow.NonlinearFamily` with the
coefficient vector ``(A, B)`` as eigenvector. :func:`fd_family` is a sparse second-order
finite-difference discretisation on a periodic grid with the eyelet at node 0.
Parameters ``Omega, k, d, mu`` (all default 0; ``|Omega| < 1``).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

import pathfollow as pf

__all__ = [
    "characteristic_matrix",
    "family",
    "fd_family",
    "unperturbed_eigenvalue",
    "crossing",
    "indices",
    "eigenfunction",
    "c_coefficient",
    "sensitivity",
    "exceptional_points",
    "branch_cut",
    "branch_cut_as_printed",
    "ep_eigenvalues",
]


def _roots(lam, Omega):
    return lam / (1 - Omega), -lam / (1 + Omega)


def characteristic_matrix(lam, Omega=0.0, k=0.0, d=0.0, mu=0.0) -> np.ndarray:
    """``T(lam)`` acting on ``(A, B)``: the two boundary conditions applied to the general solution."""
    a = 1 - Omega**2
    r = np.array(_roots(lam, Omega))
    e = 1 - np.exp(2 * np.pi * r)
    return np.array([e, r * e - (lam * d + k) / a - mu * r / a])


def _dT(lam, Omega=0.0, k=0.0, d=0.0, mu=0.0) -> np.ndarray:
    a = 1 - Omega**2
    r = np.array(_roots(lam, Omega))
    dr = np.array([1 / (1 - Omega), -1 / (1 + Omega)])
    e = 1 - np.exp(2 * np.pi * r)
    de = -2 * np.pi * dr * np.exp(2 * np.pi * r)
    return np.array([de, dr * e + r * de - d / a - mu * dr / a])


def _dT_dparam(name, lam, Omega=0.0, k=0.0, d=0.0, mu=0.0) -> np.ndarray:
    a = 1 - Omega**2
    r = np.array(_roots(lam, Omega))
    if name == "k":
        return np.array([[0, 0], [-1 / a, -1 / a]], dtype=complex)
    if name == "d":
        return np.array([[0, 0], [-lam / a, -lam / a]], dtype=complex)
    if name == "mu":
        return np.array([np.zeros(2), -r / a], dtype=complex)
    dr = np.array([lam / (1 - Omega) ** 2, lam / (1 + Omega) ** 2])
    ex = np.exp(2 * np.pi * r)
    de = -2 * np.pi * dr * ex
    row = dr * (1 - ex) + r * de - 2 * Omega * (lam * d + k) / a**2 - mu * (dr / a + 2 * Omega * r / a**2)
    return np.array([de, row])


def unperturbed_eigenvalue(n: int, eps: int, Omega):
    """``lam_n^eps = i n (1 + eps Omega)`` of the string with ``k = d = mu = 0``."""
    return 1j * n * (1 + eps * Omega)


def crossing(n: int, eps: int, m: int, delta: int) -> tuple[float, float] | None:
    """``(Omega_0, omega_0)`` of eq. (s11), or None for parallel branches."""
    if m * delta - n * eps == 0:
        return None
    return (n - m) / (m * delta - n * eps), n * m * (delta - eps) / (m * delta - n * eps)


def indices(dp, n_max: int = 12, tol: float = 1e-6) -> dict:
    """The indices ``n, epsilon, m, delta`` of the crossing (s11) of ``lam_n^eps`` and ``lam_m^delta``
    at a DP (anything with ``params["Omega"]`` and ``eigenvalue``), ``|n| <= |m|``; empty if none."""
    Omega, lam = dp.params["Omega"], complex(dp.eigenvalue)
    modes = [(n, e) for k in range(1, n_max + 1) for n in (k, -k) for e in (1, -1)]
    on = [(n, e) for n, e in modes if abs(unperturbed_eigenvalue(n, e, Omega) - lam) <= tol * max(1.0, abs(lam))]
    for i, (n, e) in enumerate(on):
        for m, d in on[i + 1 :]:
            if crossing(n, e, m, d) is not None:
                (n, e), (m, d) = sorted([(n, e), (m, d)], key=lambda q: (abs(q[0]), -q[0], -q[1]))
                return {"n": n, "epsilon": e, "m": m, "delta": d}
    return {}


def eigenfunction(lam, Omega, coefficients, phi):
    """``u(phi) = A exp(r1 phi) + B exp(r2 phi)``."""
    r1, r2 = _roots(lam, Omega)
    A, B = coefficients
    return A * np.exp(r1 * phi) + B * np.exp(r2 * phi)


def _krein(lam, v, values):
    """``sign Im int conj(u) (2 lam u + 2 Omega u') dphi`` for an imaginary eigenvalue of the conservative string."""
    if any(values[name] != 0 for name in ("k", "d", "mu")) or abs(lam.real) > 1e-9 * max(1.0, abs(lam)):
        return None
    Omega = values["Omega"]
    phi = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    r1, r2 = _roots(lam, Omega)
    u = eigenfunction(lam, Omega, v, phi)
    du = v[0] * r1 * np.exp(r1 * phi) + v[1] * r2 * np.exp(r2 * phi)
    value = np.mean(np.conj(u) * (2 * lam * u + 2 * Omega * du)).imag
    return int(np.sign(value)) or None


def family(n_max: int = 6) -> pf.NonlinearFamily:
    """The exact string as a :class:`pathfollow.NonlinearFamily`; ``campbell`` starts from the
    unperturbed eigenvalues with ``0 < |n| <= n_max`` (refined at the starting parameters)."""

    def guesses(values, window=None):
        Omega = values["Omega"]
        lams = [unperturbed_eigenvalue(n, e, Omega) for n in range(-n_max, n_max + 1) if n for e in (1, -1)]
        if window is not None:
            lams = [z for z in lams if window[0] <= z.imag <= window[1]]
        return np.array(lams)

    return pf.NonlinearFamily(
        characteristic_matrix,
        _dT,
        defaults={"Omega": 0.0, "k": 0.0, "d": 0.0, "mu": 0.0},
        guesses=guesses,
        krein=_krein,
        dT_dparam=_dT_dparam,
    )


def fd_family(n_nodes: int) -> pf.QuadraticFamily:
    """Second-order finite differences on ``n_nodes`` periodic nodes, the eyelet at node 0 (sparse).

    The boundary conditions are a point force at ``phi = 0``: ``delta(phi) ((lam d + k) u(0) + mu u'(0+))``.
    """
    if n_nodes < 8:
        raise pf.InvalidInputError(f"n_nodes must be at least 8, got {n_nodes}")
    N, h = n_nodes, 2 * np.pi / n_nodes
    ones = np.ones(N)
    D1 = sp.diags([-ones[:-1], ones[:-1]], [-1, 1], shape=(N, N), format="lil")
    D1[0, N - 1], D1[N - 1, 0] = -1, 1
    D1 = sp.csr_matrix(D1) / (2 * h)
    D2 = sp.diags([ones[:-1], -2 * ones, ones[:-1]], [-1, 0, 1], shape=(N, N), format="lil")
    D2[0, N - 1] = D2[N - 1, 0] = 1
    D2 = sp.csr_matrix(D2) / h**2
    E0 = sp.csr_matrix(([1.0 / h], ([0], [0])), shape=(N, N))
    slope0 = sp.csr_matrix(([-3 / (2 * h**2), 4 / (2 * h**2), -1 / (2 * h**2)], ([0, 0, 0], [0, 1, 2])), shape=(N, N))
    # the coefficients on one pattern: an evaluation combines data arrays (no sparse arithmetic)
    pattern = (abs(D1) + abs(D2) + abs(E0) + abs(slope0)).tocsr()
    pattern.sort_indices()
    rows, cols = np.repeat(np.arange(N), np.diff(pattern.indptr)), pattern.indices
    d1, d2, e0, s0 = (np.asarray(A[rows, cols]).ravel() for A in (D1, D2, E0, slope0))

    def on_pattern(data):
        A = sp.csr_matrix((data, pattern.indices, pattern.indptr), shape=(N, N), copy=True)
        A.eliminate_zeros()  # the entries of terms switched off (mu = 0: a narrower band)
        return A

    return pf.QuadraticFamily(
        sp.identity(N, format="csr"),
        lambda Omega=0.0, d=0.0: on_pattern(2 * Omega * d1 + d * e0),
        lambda Omega=0.0, k=0.0, mu=0.0: on_pattern((Omega**2 - 1) * d2 + k * e0 + mu * s0),
    )


# --------------------------------------------------------------------------------------------- the paper's closed forms
# at the crossings of lam_n^eps and lam_m^delta with delta = -eps (all but Omega_0 = +-1, omega_0 = 0)
def _node(n: int, m: int, eps: int):
    node = crossing(n, eps, m, -eps)
    if node is None:
        raise pf.InvalidInputError(f"the branches (n={n}, eps={eps}) and (m={m}, delta={-eps}) do not cross")
    return node


def c_coefficient(n: int, m: int, eps: int, Omega, k=0.0, d=0.0, mu=0.0) -> complex:
    """The coefficient ``c`` of eq. (s15) near the crossing of ``(n, eps)`` and ``(m, -eps)``."""
    Omega0, w0 = _node(n, m, eps)
    dO = Omega - Omega0
    im = k * (2 * d * w0 - eps * mu * (n - m)) / (16 * np.pi**2 * n * m) - 2 * (
        eps * (n + m) / 2 * dO + (m - n) / (8 * np.pi * n * m) * k
    ) * (eps / (4 * np.pi) * mu - d * (m - n) / (8 * np.pi * n * m) * w0)
    re = (
        ((eps * n + eps * m) / 2 * dO + (m - n) / (8 * np.pi * n * m) * k) ** 2
        + k**2 / (16 * np.pi**2 * n * m)
        - (d * (m + n) * w0) ** 2 / (64 * np.pi**2 * n**2 * m**2)
    )
    return complex(re, im)


def sensitivity(n: int, m: int, eps: int, Omega, k=0.0, d=0.0, mu=0.0) -> np.ndarray:
    """The two eigenvalues of eq. (s14): ``center +- i sqrt(c)``."""
    Omega0, w0 = _node(n, m, eps)
    re = -d * (n + m) / (8 * np.pi * n * m) * w0
    im = w0 + eps * (n - m) / 2 * (Omega - Omega0) + (n + m) / (8 * np.pi * n * m) * k
    root = 1j * np.sqrt(c_coefficient(n, m, eps, Omega, k, d, mu))
    return np.array([re + 1j * im + root, re + 1j * im - root])


def exceptional_points(n: int, m: int, eps: int, d: float, mu: float = 0.0) -> list[tuple[float, float]]:
    """``(Omega_EP, k_EP)`` of eq. (s16) (both signs; none when ``nm < 0`` or ``d = mu = 0``)."""
    Omega0, w0 = _node(n, m, eps)
    q = n * m * (mu**2 * n * m + d**2 * w0**2)
    if n * m < 0 or q <= 0:
        return []
    dO = eps / (8 * np.pi * n * m) * (m + n) * d**2 * w0**2 / np.sqrt(q)
    dk = d * w0 * (2 * eps * mu * n * m - d * (m - n) * w0) / (2 * np.sqrt(q))
    return [(Omega0 + dO, dk), (Omega0 - dO, -dk)]


def branch_cut(n: int, m: int, eps: int, Omega, d: float, mu: float = 0.0):
    """``k`` on the line ``Im c = 0`` of eq. (s15) through the two EPs, at ``Omega``:
    ``k = 4 pi eps n m (2 eps n m mu - d w0 (m - n)) / (d w0 (m + n)) (Omega - Omega_0)``.

    Eq. (s17) as printed, ``k = 2 pi eps (n + m) (2 eps n m mu - d w0 (m - n)) / (d w0 (m^2 + n^2)) dOmega``,
    is not the line ``Im c = 0`` of (s15) and misses the EPs (s16) whenever ``m != n`` (see
    ``branch_cut_as_printed``); solving ``Im c = 0`` for ``k`` gives the slope used here.
    """
    Omega0, w0 = _node(n, m, eps)
    return 4 * np.pi * eps * n * m * (2 * eps * n * m * mu - d * w0 * (m - n)) / (d * w0 * (m + n)) * (Omega - Omega0)


def branch_cut_as_printed(n: int, m: int, eps: int, Omega, d: float, mu: float = 0.0):
    """Eq. (s17) exactly as printed in the paper (kept for comparison; see :func:`branch_cut`)."""
    Omega0, w0 = _node(n, m, eps)
    return (
        2
        * np.pi
        * eps
        * (n + m)
        * (2 * eps * n * m * mu - d * w0 * (m - n))
        / (d * w0 * (m**2 + n**2))
        * (Omega - Omega0)
    )


def ep_eigenvalues(n: int, m: int, d: float) -> np.ndarray:
    """The double eigenvalues at the two EPs, eq. (s18) (``mu = 0``)."""
    re = -d / (4 * np.pi)
    im = 2 * n * m / (n + m)
    shift = d / (4 * np.pi) * (n - m) / np.sqrt(n * m)
    return np.array([re + 1j * (im + shift), re + 1j * (im - shift)])


def crossing_window(n: int, eps: int, m: int, delta: int, fraction: float = 0.0437):
    """``(window, start)`` for :func:`pathfollow.find_eps` at the one crossing (s11) of ``lam_n^eps`` and
    ``lam_m^delta``: the window ``Omega_0 +- fraction (1 - Omega_0)``, ``Im lam = omega_0 +- 0.01``, and the
    exact eigenpairs of the two branches at its start (``start=`` for the base diagram: only these two
    branches are followed, whatever ``m``). The default fraction keeps the start off other crossings."""
    node = crossing(n, eps, m, delta)
    if node is None:
        raise pf.InvalidInputError(f"the branches (n={n}, eps={eps}) and (m={m}, delta={delta}) do not cross")
    Omega0, w0 = node
    half = fraction * (1 - abs(Omega0)) if abs(Omega0) < 1 else fraction
    a = Omega0 - half
    start = []
    for j, e in ((n, eps), (m, delta)):
        lam = unperturbed_eigenvalue(j, e, a)
        u = np.linalg.svd(characteristic_matrix(lam, a))[2][-1].conj()
        start.append((complex(lam), u))
    return {"Omega": (a, Omega0 + half), "frequency": (w0 - 0.01, w0 + 0.01)}, start
