"""Folds against closed forms and against an independently solved extended system."""

import numpy as np
import pytest
import scipy.optimize as so

import pathfollow as pf
from problems.bratu import FOLD_1D, bratu


def test_scalar_fold_closed_form():
    br = pf.continuation(lambda x, p: x**2 - p, [1.0], 1.0, (-1, 2), direction=-1, ds=0.05)
    assert br.status == "completed" and br.p[-1] == 2.0 and br.x[-1, 0] == pytest.approx(-np.sqrt(2))
    (fold,) = br.special_points
    assert fold.kind == "fold" and fold.status == "located"
    assert abs(fold.p) <= 1e-10 and abs(fold.x[0]) <= 1e-5
    assert br.p[fold.index] == fold.p


def test_two_unknown_fold_closed_form():
    # x2 = x1^2, x1 + x2 = p: the fold is at x1 = -1/2, p = -1/4.
    F = lambda x, p: np.array([x[1] - x[0] ** 2, x[0] + x[1] - p])
    br = pf.continuation(F, [1.0, 1.0], 2.0, (-1, 3), direction=-1, ds=0.1)
    (fold,) = br.points("fold")
    assert abs(fold.p + 0.25) <= 1e-10
    assert np.allclose(fold.x, [-0.5, 0.25], atol=1e-5)
    assert np.max(br.residual) <= 1e-10


def _extended_fold(problem):
    """Discrete fold from F = 0, F_u v = 0, sum(v) = 1, solved by MINPACK (not by pathfollow)."""
    n = problem.size
    xs = np.arange(1, n + 1) / (n + 1)
    theta = 4.798714631842
    u0 = -2 * np.log(np.cosh((xs - 0.5) * theta / 2) / np.cosh(theta / 4))
    v0 = np.sin(np.pi * xs)
    A = problem.A.toarray()

    def G(z):
        u, v, p = z[:n], z[n : 2 * n], z[-1]
        Fu = A + np.diag(p * np.exp(u))
        return np.r_[A @ u + p * np.exp(u), Fu @ v, v.sum() - 1]

    def dG(z):
        u, v, p = z[:n], z[n : 2 * n], z[-1]
        e = np.exp(u)
        J = np.zeros((2 * n + 1, 2 * n + 1))
        J[:n, :n] = A + np.diag(p * e)
        J[:n, -1] = e
        J[n : 2 * n, :n] = np.diag(p * e * v)
        J[n : 2 * n, n : 2 * n] = A + np.diag(p * e)
        J[n : 2 * n, -1] = e * v
        J[-1, n : 2 * n] = 1
        return J

    sol = so.root(G, np.r_[u0, v0 / v0.sum(), FOLD_1D], jac=dG, method="hybr", tol=1e-14)
    assert sol.success and np.max(np.abs(G(sol.x))) < 1e-9
    return sol.x[-1]


@pytest.mark.parametrize("how", ["jac", "casadi", "finite-difference (sparse)"])
def test_bratu_fold_matches_extended_system(how):
    problem = bratu(50)
    kwargs = {"jac": {"jac": problem.jac}, "casadi": {}, "finite-difference (sparse)": {"jac_sparsity": problem.A}}[how]
    F = problem.dense_F() if how == "casadi" else problem.F
    br = pf.continuation(F, problem.x0, 0.0, (0, 4), ds=0.1, ds_max=0.5, stop_at=("fold",), **kwargs)
    assert br.stats["jacobian"] == {"jac": "user"}.get(how, how)
    assert br.status == "stopped"
    (fold,) = br.points("fold")
    assert abs(fold.p - _extended_fold(problem)) <= 1e-10


def test_bratu_folds_converge_at_second_order():
    ns = [20, 40, 80, 160]
    errors = []
    for n in ns:
        problem = bratu(n)
        br = pf.continuation(problem.F, problem.x0, 0.0, (0, 4), jac=problem.jac, ds=0.1, ds_max=0.5, stop_at="fold")
        errors.append(abs(br.points("fold")[0].p - FOLD_1D))
    h = 1.0 / (np.array(ns) + 1)
    slope = np.polyfit(np.log(h), np.log(errors), 1)[0]
    assert slope == pytest.approx(2.0, abs=0.05)
    assert np.all(np.diff(errors) < 0)


def test_sparse_two_dimensional_bratu_fold():
    problem = bratu(16, dim=2)
    br = pf.continuation(problem.F, problem.x0, 0.0, (0, 8), jac=problem.jac, ds=0.2, ds_max=1.0, stop_at="fold")
    (fold,) = br.points("fold")
    # the continuous fold is 6.80812; a 16 x 16 mesh is within 1e-2 of it
    assert abs(fold.p - 6.80812) < 1e-2
    assert abs(br.tangent[fold.index, -1]) < 1e-6
