"""Stability boundaries in a parameter plane, against references the code does not produce.

* The shaft (e1), isotropic (``k1 = k2 = 4``), damped (``mu1 = mu2 = mu``) with circulatory ``beta``: in
  ``z = u + i v`` the motion is ``z'' + (mu + 2 i Omega) z' + (4 - Omega^2 - i beta) z = 0``, and
  ``lam = i omega`` solves it iff ``(omega + Omega)^2 = 4`` and ``mu omega = beta``: flutter on the lines
  ``beta = mu (2 - Omega)`` and ``beta = -mu (2 + Omega)``, meeting divergence (``omega = 0``) at
  ``(2, 0)``.
* The undamped anisotropic shaft (``k2 = 4 + kappa``): ``det K = (4 - Omega^2)(4 + kappa - Omega^2)``, so
  divergence on ``Omega = 2`` and ``Omega^2 = 4 + kappa``, crossing at the DP ``(2, 0)``.
* The Fig. 1 rotor with damping: a brute-force grid of numpy ``eig`` of the companion matrix (written
  here): every grid edge whose ends differ in the number of unstable eigenvalues is crossed by a curve.
* The undamped rotor: the Krein-collision boundary leaves the DP at ``(Omega_0, 0) = (4, 0)`` along the
  paper's lines (c5), ``kappa = slope (Omega - Omega_0)`` (``problems.rotor6.bubble_boundaries``), a
  first-order formula: its error must shrink like ``kappa^2``.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import numpy as np
import pytest

import pathfollow as pf
from problems import rotor6, shaft


def test_shaft_flutter_lines_and_their_ep():
    mu = 0.2
    sb = pf.stability_boundary(
        shaft.family(), ("Omega", "beta"), {"mu1": mu, "mu2": mu}, {"Omega": (0, 4), "beta": (-1, 1)}, grid=(21, 21)
    )
    assert sb.success and {c.kind for c in sb.curves} == {"flutter"}
    on_lines = {"upper": [], "lower": []}
    for c in sb.curves:
        O, b = c.params["Omega"], c.params["beta"]
        upper, lower = np.max(np.abs(b - mu * (2 - O))), np.max(np.abs(b + mu * (2 + O)))
        assert min(upper, lower) <= 1e-10
        on_lines["upper" if upper < lower else "lower"].append((O.min(), O.max()))
    # the line beta = mu (2 - Omega) in two pieces split by the EP at (2, 0); beta = -mu (2 + Omega) to the window
    assert np.allclose(sorted(on_lines["upper"]), [(0, 2), (2, 4)], atol=1e-9)
    assert np.allclose(on_lines["lower"], [(0, 3)], atol=1e-9)
    eps = [q for c in sb.curves for q in c.points("exceptional_point")]
    assert len(eps) == 2 and all(abs(q.params["Omega"] - 2) <= 1e-9 and abs(q.params["beta"]) <= 1e-9 for q in eps)


def test_undamped_shaft_divergence_curves():
    sb = pf.stability_boundary(
        shaft.family(), ("Omega", "kappa"), None, {"Omega": (0, 4), "kappa": (-1, 1)}, grid=(21, 21)
    )
    assert sb.success and [c.kind for c in sb.curves] == ["divergence", "divergence"]
    errors = sorted(
        min(np.max(np.abs(c.params["Omega"] - 2)), np.max(np.abs(c.params["Omega"] ** 2 - 4 - c.params["kappa"])))
        for c in sb.curves
    )
    assert errors[-1] <= 1e-10
    crossings = [q for c in sb.curves for q in c.points("intersection")]
    assert crossings and all(abs(q.params["Omega"] - 2) <= 1e-3 and abs(q.params["kappa"]) <= 1e-3 for q in crossings)


def _companion_counts(fam, values_at, xs, ys):
    counts = np.zeros((len(ys), len(xs)), int)
    for j, y in enumerate(ys):
        for i, x in enumerate(xs):
            K, C, M = fam.matrices(values_at(x, y))
            n = len(M)
            A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
            lam = np.linalg.eigvals(A)
            counts[j, i] = np.count_nonzero(lam.real > 1e-9 * max(1.0, np.abs(lam).max()))
    return counts


def _crossed(sb, a, b) -> bool:
    for c in sb.curves:
        X = np.column_stack([c.params["Omega"], c.params["kappa"]])
        for p, q in zip(X[:-1], X[1:]):
            r, s = q - p, b - a
            den = r[0] * s[1] - r[1] * s[0]
            if den != 0:
                t = ((a - p)[0] * s[1] - (a - p)[1] * s[0]) / den
                u = ((a - p)[0] * r[1] - (a - p)[1] * r[0]) / den
                if -1e-9 <= t <= 1 + 1e-9 and -1e-9 <= u <= 1 + 1e-9:
                    return True
    return False


def test_rotor_boundary_crosses_every_edge_where_the_count_changes():
    fam, fixed = rotor6.family(), {"delta": 0.1, "nu": 0.2}
    window = {"Omega": (0, 8), "kappa": (-0.5, 0.5)}
    sb = pf.stability_boundary(fam, ("Omega", "kappa"), fixed, window, grid=(41, 21))
    assert sb.success, sb.message
    xs, ys = np.linspace(0.05, 7.95, 30), np.linspace(-0.47, 0.47, 12)  # another grid than the function's
    counts = _companion_counts(fam, lambda x, y: fam.resolve({**fixed, "Omega": x, "kappa": y}), xs, ys)
    edges = 0
    for j in range(len(ys)):
        for i in range(len(xs)):
            for di, dj in ((1, 0), (0, 1)):
                if i + di < len(xs) and j + dj < len(ys) and counts[j, i] != counts[j + dj, i + di]:
                    edges += 1
                    assert _crossed(sb, np.array([xs[i], ys[j]]), np.array([xs[i + di], ys[j + dj]])), (xs[i], ys[j])
    assert edges > 10
    ax = sb.plot()
    assert ax.get_xlabel() == "Omega"


def test_krein_collision_boundary_leaves_the_dp_along_the_lines_c5():
    fam = rotor6.family()
    sb = pf.stability_boundary(
        fam, ("Omega", "kappa"), {"delta": 0.0, "nu": 0.0}, {"Omega": (3, 5), "kappa": (-0.3, 0.3)}, grid=(21, 13)
    )
    assert sb.success, sb.message
    b1, b2 = next(
        (a, b)
        for i, a in enumerate(rotor6.unperturbed_branches())
        for b in rotor6.unperturbed_branches()[i + 1 :]
        if rotor6.crossing(a, b) and abs(rotor6.crossing(a, b)[0] - 4) < 1e-12 and rotor6.crossing(a, b)[1] > 0
    )
    slopes = rotor6.bubble_boundaries(b1, b2)
    flutter = [c for c in sb.curves if c.kind == "flutter" and c.mode == "exceptional"]
    assert len(flutter) == 4 and all(c.points("diabolical_point") for c in flutter)
    for c in flutter:
        O, k = c.params["Omega"], c.params["kappa"]
        near = (np.abs(k) > 0.01) & (np.abs(k) < 0.15)
        slope = min(slopes, key=lambda m: np.max(np.abs(k[near] - m * (O[near] - 4))))
        error = np.abs(O[near] - 4 - k[near] / slope)
        order = np.polyfit(np.log(np.abs(k[near])), np.log(error), 1)[0]
        assert 1.7 <= order <= 2.3, order
    import networkx as nx

    g = pf.add_stability_boundary(nx.MultiDiGraph(), sb)  # the four curves end at one DP node
    (dp,) = [n for n, a in g.nodes(data=True) if a["kind"] == "DP"]
    assert abs(g.nodes[dp]["params"]["Omega"] - 4) <= 0.05 and g.number_of_edges(dp, dp) == 4


def test_boundary_edges_in_the_singularity_graph(tmp_path):
    import networkx as nx

    mu = 0.2
    sb = pf.stability_boundary(
        shaft.family(), ("Omega", "beta"), {"mu1": mu, "mu2": mu}, {"Omega": (0, 4), "beta": (-1, 1)}, grid=(21, 21)
    )
    g = pf.add_stability_boundary(nx.MultiDiGraph(plane=["Omega", "beta"]), sb)
    eps = [n for n, a in g.nodes(data=True) if a["kind"] == "EP"]
    assert len(eps) == 1 and abs(g.nodes[eps[0]]["params"]["Omega"] - 2) <= 1e-9  # both flutter pieces meet there
    edges = [(a, b, d) for a, b, d in g.edges(data=True) if d["kind"] == "stability_boundary"]
    assert len(edges) == 2 and all(a == b == eps[0] and d["boundary"] == "flutter" for a, b, d in edges)
    pf.write_graph(g, tmp_path / "g.json")
    back = pf.read_graph(tmp_path / "g.json")
    assert sorted(d["boundary"] for *_, d in back.edges(data=True)) == ["flutter", "flutter"]
    with pytest.raises(pf.InvalidInputError, match="plane"):
        pf.add_stability_boundary(nx.MultiDiGraph(plane=["Omega", "kappa"]), sb)


def test_plot_plane_shades_the_unstable_regions():
    import networkx as nx

    sb = pf.stability_boundary(
        shaft.family(), ("Omega", "beta"), {"mu1": 0.2, "mu2": 0.2}, {"Omega": (0, 4), "beta": (-1, 1)}, grid=(11, 11)
    )
    g = pf.add_stability_boundary(nx.MultiDiGraph(plane=["Omega", "beta"]), sb)
    ax = pf.plot_plane(g, boundary=sb)
    assert ax.collections  # the shading
    assert len(ax.lines) >= 2 * len(sb.curves)  # the curves from the boundary and from the graph's edges


@pytest.mark.parametrize("grid", [(5,), (5, 5, 5)])
def test_a_grid_of_other_than_two_sizes_is_refused(grid):
    # mypy found it (the CLI passed a tuple of any length): (5,) raised IndexError, (5, 5, 5) ran on 5 x 5
    with pytest.raises(pf.InvalidInputError, match="grid must be two integers"):
        pf.stability_boundary(
            rotor6.family(),
            ("Omega", "kappa"),
            {"delta": 0.1, "nu": 0.2},
            {"Omega": (1.35, 1.5), "kappa": (0.15, 0.3)},
            grid=grid,
        )
