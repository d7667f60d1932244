"""Crossings of a sparse diagram (the tracker's corrector) against independent references.

References: the discrete dispersion relation of the unperturbed FD string (modes
``e^{i n phi}`` of the periodic mesh: ``lam^2 + 2 i Omega s_n lam + (1 - Omega^2) c_n = 0`` with
``s_n = sin(n h) / h``, ``c_n = 4 sin^2(n h / 2) / h^2``), whose crossings are roots of closed-form
functions; and, for the damped string with its eyelet, the same family as dense matrices, whose
branches between their points are evaluated by Newton on the eigenpair system (a different
corrector on a different representation), checked in turn by dense ``eig`` at the located values.
"""

import itertools

import numpy as np
import pytest
import scipy.linalg as sla
import scipy.optimize as so

import pathfollow as pf
from problems import string

N = 48
H = 2 * np.pi / N
P_EVAL = np.linspace(0.0, 0.5, 51)


def frequency(n: int, Omega):
    """``Im lam`` of the positive-frequency root of mode ``n`` (both signs of ``n``: the two waves)."""
    s, c = np.sin(n * H) / H, 4 * np.sin(n * H / 2) ** 2 / H**2
    return -Omega * s + np.sqrt(Omega**2 * s**2 + (1 - Omega**2) * c)


def dense_copy(fam):
    """``fam`` with dense coefficient matrices (the same parameters)."""
    at = lambda **v: fam.matrices(fam.resolve(v))
    return pf.QuadraticFamily(
        np.eye(fam.n),
        lambda Omega=0.0, d=0.0: at(Omega=Omega, d=d)[1].toarray(),
        lambda Omega=0.0, k=0.0, mu=0.0: at(Omega=Omega, k=k, mu=mu)[0].toarray(),
    )


def test_unperturbed_dps_are_the_roots_of_the_dispersion_relation():
    # shift 3.5i, 8 branches: the waves n = +-2 .. +-5, crossing where n (1 + Omega) ~ m (1 - Omega)
    cd = pf.campbell(string.fd_family(N), "Omega", (0.0, 0.5), p_eval=P_EVAL, k=8, shift=3.5j, method="track")
    assert cd.status == "completed"
    modes = [n for m in range(2, 6) for n in (m, -m)]
    expected = []
    for n, m in itertools.combinations(modes, 2):
        g = lambda q, n=n, m=m: frequency(n, q) - frequency(m, q)
        if g(1e-12) * g(0.5) < 0:
            Omega = so.brentq(g, 1e-12, 0.5, xtol=1e-15)
            expected.append((Omega, frequency(n, Omega)))
    assert len(expected) == 6
    found = [c for c in cd.crossings if c.p > 0]
    assert all(c.kind == "crossing" for c in found)
    assert len(found) == len(expected)
    for Omega, omega in expected:
        hits = [c for c in found if abs(c.p - Omega) <= 1e-9 and abs(c.eigenvalue - 1j * omega) <= 1e-9 * abs(omega)]
        assert len(hits) == 1, (Omega, omega)


@pytest.fixture(scope="module")
def damped():
    fam = string.fd_family(N)
    options = dict(fixed={"d": 0.1, "k": 0.5}, k=6, shift=3.5j, p_eval=P_EVAL, method="track")
    return (
        fam,
        pf.campbell(fam, "Omega", (0.0, 0.5), **options),
        pf.campbell(dense_copy(fam), "Omega", (0.0, 0.5), **options),
    )


def test_damped_string_crossings_are_the_dense_ones(damped):
    fam, sparse, dense = damped
    assert sparse.status == dense.status == "completed"
    scale = max(np.max(np.abs(br.eigenvalue)) for br in sparse.branches)
    # the same branches (same starts, same tracker): the crossings of the two evaluators must agree
    for a, b in zip(sparse.branches, dense.branches):
        assert np.max(np.abs(a.eigenvalue - b.eigenvalue)) <= 1e-9 * scale
    got, ref = sparse.crossings, dense.crossings
    assert len(got) == len(ref) >= 5
    for c, r in zip(got, ref):
        assert (c.kind, c.branches) == (r.kind, r.branches)
        assert abs(c.p - r.p) <= 1e-9
        assert abs(c.eigenvalue - r.eigenvalue) <= 1e-9 * scale


def test_damped_string_crossings_are_where_dense_eig_says(damped):
    # at each located value, the two eigenvalues of the dense pencil nearest the branches' differ in the
    # crossing part by no more than rounding allows, and by far more a little way off (the sign changes)
    fam, sparse, _ = damped
    values = fam.resolve({"d": 0.1, "k": 0.5})
    scale = max(np.max(np.abs(br.eigenvalue)) for br in sparse.branches)

    def pair(c, q):
        K, C, M = (A.toarray() for A in fam.matrices({**values, "Omega": q}))
        n = fam.n
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-K, -C]])
        lam = sla.eigvals(A)
        near = [
            lam[
                np.argmin(
                    np.abs(
                        lam
                        - np.interp(q, sparse.branches[i].p, sparse.branches[i].eigenvalue.imag) * 1j
                        - np.interp(q, sparse.branches[i].p, sparse.branches[i].eigenvalue.real)
                    )
                )
            ]
            for i in c.branches
        ]
        return near[0] - near[1]

    located = [c for c in sparse.crossings if c.kind in ("decay_rate", "frequency")]
    assert len(located) >= 10
    for c in located[::6]:  # a sample: three dense eigensolves each
        part = np.real if c.kind == "decay_rate" else np.imag
        assert abs(part(pair(c, c.p))) <= 1e-9 * scale
        step = 1e-6  # the difference there is its slope times this, far above rounding
        assert part(pair(c, c.p - step)) * part(pair(c, c.p + step)) < 0
