"""The circular string (s4)-(s5): exact eigenvalues through the characteristic determinant, and FD convergence."""

import itertools

import numpy as np
import pytest

import pathfollow as pf
from pathfollow.starts import initial_eigenpairs
from problems import string

N_MAX = 4


@pytest.fixture(scope="module")
def mesh():
    return pf.campbell(string.family(N_MAX), "Omega", (0.0, 0.9))


def test_unperturbed_branches_are_exact(mesh):
    lines = [(n, e) for n in range(-N_MAX, N_MAX + 1) if n for e in (1, -1)]
    matched = []
    for br in mesh.branches:
        assert br.status == "completed"
        errors = [np.max(np.abs(br.eigenvalue - string.unperturbed_eigenvalue(n, e, br.p))) for n, e in lines]
        assert min(errors) <= 1e-10
        matched.append(int(np.argmin(errors)))
    assert sorted(matched) == list(range(len(lines)))


def test_crossings_of_s11_with_definite_signature(mesh):
    lines = [(n, e) for n in range(-N_MAX, N_MAX + 1) if n for e in (1, -1)]
    expected = set()
    for (n, e), (m, d) in itertools.combinations(lines, 2):
        node = string.crossing(n, e, m, d)
        if node is not None and 0 < node[0] <= 0.9:
            expected.add((round(node[0], 9), round(node[1], 9), n * m > 0))
    found = {(round(c.p, 9), round(c.eigenvalue.imag, 9), c.signature == "definite") for c in mesh.crossings if c.p > 0}
    assert found == expected
    assert all(c.kind == "crossing" for c in mesh.crossings)


def test_exact_eigenvalues_solve_the_boundary_problem():
    # a perturbed string: the eigenfunction built from (A, B) satisfies (s5)
    values = {"Omega": 0.3, "k": 0.5, "d": 0.3, "mu": 0.2}
    cd = pf.campbell(string.family(2), "Omega", (0.3, 0.4), fixed={"k": 0.5, "d": 0.3, "mu": 0.2})
    for br in cd.branches:
        lam, v = br.eigenvalue[0], br.eigenvector[0]
        u = lambda phi, lam=lam, v=v: string.eigenfunction(lam, 0.3, v, phi)
        r1, r2 = lam / 0.7, -lam / 1.3
        du = lambda phi, v=v, r1=r1, r2=r2: v[0] * r1 * np.exp(r1 * phi) + v[1] * r2 * np.exp(r2 * phi)
        a = 1 - 0.3**2
        assert abs(u(0) - u(2 * np.pi)) <= 1e-9 * np.abs(v).max()
        jump = du(0) - du(2 * np.pi) - ((lam * values["d"] + values["k"]) * u(0) + values["mu"] * du(0)) / a
        assert abs(jump) <= 1e-8 * (1 + abs(lam)) * np.abs(v).max()


def test_finite_differences_converge_at_second_order():
    values = {"Omega": 0.3, "k": 0.5, "d": 0.3, "mu": 0.2}
    exact = pf.campbell(
        string.family(2), "Omega", (0.3, 0.31), fixed={"k": 0.5, "d": 0.3, "mu": 0.2}, window=(0.5, 1.5)
    )
    targets = [br.eigenvalue[0] for br in exact.branches]
    assert len(targets) >= 2
    sizes = np.array([100, 200, 400, 800])
    errors = []
    for N in sizes:
        fam = string.fd_family(N)
        lam, _ = initial_eigenpairs(fam, fam.resolve(values), k=6, shift=1.0j)
        errors.append([np.min(np.abs(lam - z)) for z in targets])
    for column in np.array(errors).T:
        slope = np.polyfit(np.log(2 * np.pi / sizes), np.log(column), 1)[0]
        assert slope == pytest.approx(2.0, abs=0.1)
