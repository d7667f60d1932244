"""Normal-form coefficients of codimension-one and -two equilibrium bifurcations.

Formulas of Kuznetsov, *Elements of Applied Bifurcation Theory* (3rd ed., Springer 2004):
the first Lyapunov coefficient of a Hopf point (eq. (3.20), written for ``n`` dimensions in
§5.4), the cusp coefficient (§8.2), and the Bogdanov-Takens coefficients ``a, b`` (§8.4,
eq. (8.52)). ``B`` and ``C`` are the second and third derivatives of ``F`` in ``x`` at the
point (:class:`~pathfollow.derivatives.Derivatives`); ``<p, q> = conj(p)^T q``.
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .derivatives import Derivatives
from .linalg import Factorization, bordered_singular

__all__ = ["first_lyapunov", "cusp_coefficient", "bogdanov_takens_coefficients"]


def _solve(A, rhs: np.ndarray) -> np.ndarray:
    return Factorization(sp.csc_matrix(A) if sp.issparse(A) else A).solve(rhs)


def _bordered_solve(A, q: np.ndarray, p: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """A solution ``y`` of ``A y = rhs`` for singular ``A`` (right and left null vectors ``q``, ``p``;
    ``<p, rhs> = 0``), the one with ``<q, y> = 0``: from the bordered system ``[[A, p], [q^H, 0]]``."""
    n = len(q)
    M = bordered_singular(A, p, q)
    b = np.r_[rhs, 0.0]
    return Factorization(M).solve(b.astype(np.result_type(M.dtype, b.dtype)))[:n]


def first_lyapunov(
    derivs: Derivatives, x: np.ndarray, P: np.ndarray, omega: float, A, q: np.ndarray, p: np.ndarray
) -> float:
    """``l1`` at a Hopf point with ``A q = i omega q`` and ``A^T p = -i omega p`` (any scaling: ``q`` is made a
    unit vector and ``<p, q> = 1``). Negative: supercritical (a stable cycle is born); positive: subcritical."""
    q = q / np.linalg.norm(q)
    p = p / np.conj(np.vdot(p, q))
    n = len(q)
    eye = sp.identity(n, format="csc") if sp.issparse(A) else np.eye(n)
    B = lambda u, v: derivs.B(x, P, u, v)
    h11 = _solve(A, B(q, q.conj()))
    h20 = _solve(2j * omega * eye - A, B(q, q))
    c = np.vdot(p, derivs.C(x, P, q, q, q.conj())) - 2 * np.vdot(p, B(q, h11)) + np.vdot(p, B(q.conj(), h20))
    return float(c.real / (2 * omega))


def cusp_coefficient(derivs: Derivatives, x, P, A, q: np.ndarray, p: np.ndarray) -> float:
    """``c`` of the cusp normal form ``w' = b1 + b2 w + c w^3`` (Kuznetsov (8.17)) at a fold with
    ``<p, B(q, q)> = 0``; ``A q = 0``, ``A^T p = 0``, scaled to ``|q| = 1``, ``<p, q> = 1``."""
    q = q / np.linalg.norm(q)
    p = p / np.vdot(p, q)
    Bqq = derivs.B(x, P, q, q)
    h2 = _bordered_solve(A, q, p, -(Bqq - np.vdot(p, Bqq) * q))
    return float(np.real(np.vdot(p, derivs.C(x, P, q, q, q) + 3 * derivs.B(x, P, q, h2))) / 6)


def bogdanov_takens_coefficients(derivs: Derivatives, x, P, A, q0: np.ndarray, p1: np.ndarray) -> tuple[float, float]:
    """``(a, b)`` of the Bogdanov-Takens normal form ``w0' = w1, w1' = b1 + b2 w0 + a w0^2 + b w0 w1``
    (Kuznetsov (8.52)): from the Jordan chains ``A q0 = 0, A q1 = q0`` and ``A^T p1 = 0, A^T p0 = p1``
    normalised by ``<p0, q0> = <p1, q1> = 1``, ``<p1, q0> = <p0, q1> = 0`` and ``|q0| = 1`` (the sign of ``q0``
    flips both: ``(a, b)`` and ``(-a, -b)`` are the same normal form)."""
    q0 = q0 / np.linalg.norm(q0)
    q1 = _bordered_solve(A, q0, p1, q0)
    AT = A.T
    p0 = _bordered_solve(AT, p1, q0, p1)
    # normalise: <p0, q0> = 1 fixes p0's scale together with p1 (<p1, q1> = <p0, A q1> = <p0, q0>)
    p0, p1 = p0 / np.vdot(p0, q0), p1 / np.vdot(p0, q0)
    p0 = p0 - np.vdot(p0, q1) * p1 / np.vdot(p1, q1)  # <p0, q1> = 0 (adds a multiple of p1: <p1, q0> = 0)
    B00, B01 = derivs.B(x, P, q0, q0), derivs.B(x, P, q0, q1)
    a = 0.5 * np.vdot(p1, B00)
    b = np.vdot(p0, B00) + np.vdot(p1, B01)
    return float(np.real(a)), float(np.real(b))


def _hopf_basis(A, omega: float, q: np.ndarray, p: np.ndarray):
    """``q`` unit, ``<p, q> = 1`` and the identity of ``A``'s kind."""
    q = q / np.linalg.norm(q)
    p = p / np.conj(np.vdot(p, q))
    eye = sp.identity(len(q), format="csc") if sp.issparse(A) else np.eye(len(q))
    return q, p, eye


def second_lyapunov(
    derivs: Derivatives, x: np.ndarray, P: np.ndarray, omega: float, A, q: np.ndarray, p: np.ndarray
) -> float:
    """``l2 = Re c2 / omega`` of the Bautin normal form ``z' = (b1 + i omega) z + c1 z |z|^2 + c2 z |z|^4`` at a
    generalised Hopf point (``l1 = 0``), Kuznetsov (8.23): the fifth-order coefficient ``g32 = 12 c2`` from the
    centre-manifold coefficients ``h_jk`` up to order four. ``q``, ``p`` as for :func:`first_lyapunov`."""
    q, p, eye = _hopf_basis(A, omega, q, p)
    qb = q.conj()
    B, C = (lambda *v: derivs.B(x, P, *v)), (lambda *v: derivs.C(x, P, *v))
    D, E = (lambda *v: derivs.D(x, P, *v)), (lambda *v: derivs.E(x, P, *v))
    iw = 1j * omega
    h20 = _solve(2 * iw * eye - A, B(q, q))
    h11 = -_solve(A, B(q, qb))
    h30 = _solve(3 * iw * eye - A, C(q, q, q) + 3 * B(q, h20))
    r21 = C(q, q, qb) + 2 * B(q, h11) + B(h20, qb)
    g21 = np.vdot(p, r21)  # (= 2 c1; purely imaginary here)
    h21 = _bordered_solve(A - iw * eye, q, p, g21 * q - r21)  # (A - i omega) h21 = g21 q - r21, <p, h21> = 0 below
    h21 = h21 - np.vdot(p, h21) * q
    h12, h02 = h21.conj(), h20.conj()
    r31 = D(q, q, q, qb) + 3 * C(q, q, h11) + 3 * C(q, qb, h20) + 3 * B(h20, h11) + 3 * B(h21, q) + B(h30, qb)
    h31 = _solve(2 * iw * eye - A, r31 - 3 * g21 * h20)
    c20 = C(qb, qb, h20)
    b21 = B(h21, qb)
    r22 = (
        D(q, q, qb, qb) + 4 * C(q, qb, h11) + c20 + c20.conj() + 2 * (b21 + b21.conj()) + 2 * B(h11, h11) + B(h20, h02)
    )
    h22 = -_solve(A, r22)
    r32 = (
        E(q, q, q, qb, qb)
        + 6 * D(q, q, qb, h11)
        + 3 * D(qb, qb, q, h20)
        + D(q, q, q, h02)
        + 6 * C(h11, h11, q)
        + 6 * C(qb, h20, h11)
        + 6 * C(qb, q, h21)
        + 3 * C(q, h20, h02)
        + 3 * C(q, q, h12)
        + C(qb, qb, h30)
        + 6 * B(h21, h11)
        + 3 * B(h22, q)
        + 3 * B(h20, h12)
        + 2 * B(h31, qb)
        + B(h30, h02)
    )
    return float(np.real(np.vdot(p, r32)) / (12 * omega))


def double_hopf_coefficients(derivs: Derivatives, x, P, A, pairs) -> dict[str, float]:
    """``p11, p12, p21, p22`` of the double-Hopf normal form in amplitudes,
    ``r1' = r1 (m1 + p11 r1^2 + p12 r2^2)``, ``r2' = r2 (m2 + p21 r1^2 + p22 r2^2)`` (Kuznetsov §8.6,
    ``p_jk = Re g_jk``): the real parts of the cubic coefficients of ``z1 |z1|^2``, ``z1 |z2|^2``, ``z2 |z1|^2``,
    ``z2 |z2|^2`` on the centre manifold. ``pairs``: ``[(omega_k, q_k, p_k)]`` for the two pairs ``+-i omega_k``."""
    basis = []
    for omega, q, p in pairs:
        q, p, eye = _hopf_basis(A, omega, q, p)
        basis.append((omega, q, p))
    (w1, q1, p1), (w2, q2, p2) = basis
    B, C = (lambda *v: derivs.B(x, P, *v)), (lambda *v: derivs.C(x, P, *v))
    h1100, h0011 = -_solve(A, B(q1, q1.conj())), -_solve(A, B(q2, q2.conj()))
    h2000, h0020 = _solve(2j * w1 * eye - A, B(q1, q1)), _solve(2j * w2 * eye - A, B(q2, q2))
    h1010, h1001 = _solve(1j * (w1 + w2) * eye - A, B(q1, q2)), _solve(1j * (w1 - w2) * eye - A, B(q1, q2.conj()))
    g2100 = 0.5 * np.vdot(p1, C(q1, q1, q1.conj()) + B(h2000, q1.conj()) + 2 * B(h1100, q1))
    g1011 = np.vdot(p1, C(q1, q2, q2.conj()) + B(h1010, q2.conj()) + B(h1001, q2) + B(h0011, q1))
    g1110 = np.vdot(p2, C(q1, q1.conj(), q2) + B(h1010, q1.conj()) + B(h1001.conj(), q1) + B(h1100, q2))
    g0021 = 0.5 * np.vdot(p2, C(q2, q2, q2.conj()) + B(h0020, q2.conj()) + 2 * B(h0011, q2))
    return {"p11": float(g2100.real), "p12": float(g1011.real), "p21": float(g1110.real), "p22": float(g0021.real)}


def zero_hopf_coefficients(
    derivs: Derivatives, x, P, A, q0: np.ndarray, p0: np.ndarray, omega: float, q1: np.ndarray, p1: np.ndarray
) -> dict[str, float]:
    """The quadratic coefficients of the zero-Hopf normal form ``w0' = b w0^2 + c |w1|^2``,
    ``w1' = i omega w1 + d w0 w1`` (Kuznetsov §8.5, before the cubic terms): ``b = <p0, B(q0, q0)> / 2``,
    ``c = <p0, B(q1, conj q1)>``, ``d = <p1, B(q0, q1)>`` (complex: ``Re d`` given, and ``theta = Re d / b``),
    for ``A q0 = 0``, ``A q1 = i omega q1`` with unit ``q``s and ``<p0, q0> = <p1, q1> = 1``."""
    q0, q1 = q0 / np.linalg.norm(q0), q1 / np.linalg.norm(q1)
    p0, p1 = p0 / np.conj(np.vdot(p0, q0)), p1 / np.conj(np.vdot(p1, q1))
    B = lambda *v: derivs.B(x, P, *v)
    b = 0.5 * np.vdot(p0, B(q0, q0)).real
    c = np.vdot(p0, B(q1, q1.conj())).real
    d = np.vdot(p1, B(q0, q1))
    return {"b": float(b), "c": float(c), "d_real": float(d.real), "theta": float(d.real / b) if b else float("nan")}
