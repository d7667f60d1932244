"""The figures of the paper (Kirillov 2009), computed on pathfollow's public API.

Each ``figN()`` returns ``(figure, data)``: a matplotlib figure with the paper's panels and
the objects it shows (Campbell diagrams, surfaces, EPs, singularity graphs), so notebooks and
tests can check the numbers against the paper's formulas. :data:`FIGURES` maps file stems to
these functions; :func:`graphs` builds one singularity graph per model.
"""

from __future__ import annotations

from functools import partial
from typing import Any

import numpy as np

import pathfollow as pf

from . import rotor6, shaft, string

__all__ = [
    "FIGURES",
    "MODELS",
    "graphs",
    "mixed_signature_perturbation",
    "summary_rows",
    "fig1",
    "fig2",
    "fig3",
    "fig4a",
    "fig4",
    "fig5",
    "fig6",
    "fig7",
]

DEFINITE = (rotor6.UnperturbedBranch(1, 1, 1, 1.0), rotor6.UnperturbedBranch(2, 1, -1, 3.0))
"""The rotor's definite crossing at Omega = 2/3, lambda = 5i/3 (s = 1, t = 2)."""
MIXED = (rotor6.UnperturbedBranch(1, -1, 1, 1.0), rotor6.UnperturbedBranch(2, 1, -1, 3.0))
"""The rotor's mixed crossing at Omega = 4/3, lambda = i/3 (a reflected wave meets a backward one)."""

MODELS: dict[str, dict[str, Any]] = {
    "rotor6": dict(
        family=rotor6.family,
        plane=("Omega", "kappa"),
        fixed={"delta": 0.1, "nu": 0.2},
        window={"Omega": (0.0, 2.5), "frequency": (0.0, 10.0)},
        labels=rotor6.indices,
    ),
    "shaft": dict(
        family=shaft.family,
        plane=("Omega", "kappa"),
        fixed={"mu1": 0.1, "mu2": 0.2, "beta": 0.2},
        window={"Omega": (-3.0, 3.0), "frequency": (0.0, 5.0)},
        labels=partial(rotor6.indices, n=1, omega=(2.0,)),
    ),  # (e1) is (i1) with n = 1, omega_1 = 2
    "string": dict(
        family=string.family,
        plane=("Omega", "k"),
        fixed={"d": 0.3, "mu": 0.0},
        window={"Omega": (0.0, 0.99), "frequency": (0.0, 4.0)},
        labels=string.indices,
    ),
}
"""Each model's default singularity-graph study: the paper's plane, perturbation and window."""


def _figure(rows: int, cols: int, size=(4.2, 3.6), projection=None, title: str = ""):
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(size[0] * cols, size[1] * rows), layout="constrained")
    axes = [fig.add_subplot(rows, cols, i + 1, projection=projection) for i in range(rows * cols)]
    if title:
        fig.suptitle(title)
    return fig, axes


def _label(ax, letter: str, text: str = "") -> None:
    ax.set_title(f"({letter}) {text}" if letter else text, loc="left", fontsize=10)


def _grid(center: float, half: float, n: int) -> np.ndarray:
    return np.linspace(center - half, center + half, n)


# ------------------------------------------------------------------------------------------------------------ Fig. 1
def fig1(span: tuple[float, float] = (0.0, 3.0), n_eval: int = 301):
    """Campbell diagrams of the rotor: (a) unperturbed, (b, c) ``kappa K1`` with kappa = 0.2,
    (d-f) the full Fig. 1 perturbation (a 3-D view, the frequencies and the decay rates)."""
    fam = rotor6.family()
    p_eval = np.linspace(*span, n_eval)
    cds = {
        "unperturbed": pf.campbell(fam, "Omega", span, p_eval=p_eval),
        "stiffness": pf.campbell(fam, "Omega", span, {"kappa": 0.2}, p_eval=p_eval),
        "perturbed": pf.campbell(fam, "Omega", span, rotor6.FIG1, p_eval=p_eval),
    }
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(13, 8), layout="constrained")
    # list[Any]: the stubs' add_subplot gives Axes, also for the 3-D one (set_zlabel)
    panels: list[Any] = [fig.add_subplot(2, 3, i + 1, projection="3d" if i == 3 else None) for i in range(6)]
    pf.plot_campbell(cds["unperturbed"], "imag", panels[0])
    pf.plot_campbell(cds["stiffness"], "imag", panels[1])
    pf.plot_campbell(cds["stiffness"], "real", panels[2])
    cmap = plt.get_cmap("tab20")
    for i, b in enumerate(cds["perturbed"].branches):
        if np.any(b.eigenvalue.imag >= 0):
            panels[3].plot(b.p, b.eigenvalue.real, b.eigenvalue.imag, color=cmap(i % 20), lw=1)
    panels[3].set_xlabel("Omega")
    panels[3].set_ylabel("Re λ")
    panels[3].set_zlabel("Im λ")
    panels[3].set_zlim(0, 10)
    pf.plot_campbell(cds["perturbed"], "imag", panels[4])
    pf.plot_campbell(cds["perturbed"], "real", panels[5])
    for ax, letter, text in zip(
        panels, "abcdef", ["unperturbed (i5)", "kappa = 0.2", "kappa = 0.2", "kappa, delta, nu = 0.2, 0.1, 0.2", "", ""]
    ):
        _label(ax, letter, text)
        if letter != "d":
            ax.set_xlim(*span)
    for ax in panels[:2] + panels[4:5]:
        ax.set_ylim(-0.5, 10)
    return fig, cds


# ------------------------------------------------------------------------------------------------------------ Fig. 2
def fig2(half: float = 0.1, n: int = 21, kappa_cut: float = 0.06):
    """MacKay's cones under ``kappa K1``: (a) the near-vertical cone of ``Im lam`` at the definite
    crossing (2/3, 5i/3); (b) ``Im lam`` and (c) ``Re lam`` at the mixed crossing (4/3, i/3), with
    the cross-sections at ``kappa = kappa_cut`` in bold."""
    fam = rotor6.family()
    data = {}
    fig, axes = _figure(1, 3, (4.6, 4.2), "3d")
    for key, (b1, b2), parts, panels in (
        ("definite", DEFINITE, ["imag"], axes[:1]),
        ("mixed", MIXED, ["imag", "real"], axes[1:]),
    ):
        Omega0, omega0 = rotor6._node(b1, b2)
        x, y = _grid(Omega0, half, n), np.linspace(-half, half, n)
        S = pf.eigenvalue_surfaces(fam, ("Omega", "kappa"), x, y, 1j * omega0, sheets=2)
        cut = [
            pf.follow_eigenvalue(
                fam,
                "Omega",
                (x[0], x[-1]),
                *_pair_at(fam, x[0], kappa_cut, 1j * omega0, s),
                {"kappa": kappa_cut},
                p_eval=x,
            )
            for s in range(2)
        ]
        data[key] = {"surfaces": S, "section": cut, "crossing": (Omega0, omega0)}
        for part, ax in zip(parts, panels):
            pf.plot_surfaces(S, part, ax, cmap="Greys" if part == "real" else "viridis")
            for b in cut:
                ax.plot(b.p, np.full(b.p.size, kappa_cut), getattr(b.eigenvalue, part), color="k", lw=2.5)
    _label(axes[0], "a", "definite: Im λ")
    _label(axes[1], "b", "mixed: Im λ")
    _label(axes[2], "c", "mixed: Re λ")
    return fig, data


def _pair_at(fam, Omega, kappa, center, s, fixed=None) -> tuple[complex, np.ndarray]:
    """The ``s``-th eigenpair nearest ``center`` at ``(Omega, kappa)`` (a start for ``follow_eigenvalue``)."""
    from pathfollow.starts import initial_eigenpairs

    lam, U = initial_eigenpairs(fam, fam.resolve({**(fixed or {}), "Omega": Omega, "kappa": kappa}))
    k = np.argsort(np.abs(lam - center))[s]
    return lam[k], U[:, k]


# ------------------------------------------------------------------------------------------------------------ Fig. 3
def _coffee_filter(fam, fixed, b1, b2, half_x, half_y, n, title_im, title_re, axes, letters):
    """Surfaces near the crossing of ``b1``, ``b2`` under ``fixed`` with the EPs and cuts of the
    crossing's singularity graph drawn on them."""
    Omega0, omega0 = rotor6.crossing(b1, b2)
    x, y = _grid(Omega0, half_x, n), np.linspace(-half_y, half_y, n)
    window = {"Omega": (x[0], x[-1]), "frequency": (omega0 - 1e-6, omega0 + 1e-6)}
    g = pf.singularity_graph(
        fam,
        ("Omega", "kappa"),
        fixed,
        window,
        cut_window={"Omega": (x[0], x[-1]), "kappa": (y[0], y[-1])},
        labels=rotor6.indices,
    )
    S = pf.eigenvalue_surfaces(fam, ("Omega", "kappa"), x, y, 1j * omega0, fixed, sheets=2)
    eps = [a for _, a in g.nodes(data=True) if a["kind"] == "EP"]
    cuts = [a for *_, a in g.edges(data=True) if a["kind"] in ("branch_cut", "ray")]
    for part, ax, letter, title in (("imag", axes[0], letters[0], title_im), ("real", axes[1], letters[1], title_re)):
        pf.plot_surfaces(S, part, ax, eps, cuts, cmap="Greys" if part == "real" else "viridis")
        _label(ax, letter, title)
    return {"graph": g, "surfaces": S, "eps": eps, "cuts": cuts, "crossing": (Omega0, omega0)}


def fig3(fixed=None, n: int = 25):
    """The double coffee filter ``Im lam`` and the viaduct ``Re lam`` at the rotor's definite crossing
    (2/3, 5i/3) under ``delta D1 + nu N1`` (default delta = 0.02, nu = 0.04), EPs and cuts marked."""
    fixed = dict(fixed or {"delta": 0.02, "nu": 0.04})
    fig, axes = _figure(1, 2, (5.5, 4.8), "3d")
    data = _coffee_filter(
        rotor6.family(), fixed, *DEFINITE, 0.06, 0.08, n, "double coffee filter Im λ", "viaduct Re λ", axes, "ab"
    )
    data["fixed"] = fixed
    return fig, data


# ----------------------------------------------------------------------------------------------------------- Fig. 4a
def mixed_signature_perturbation(ratio: float):
    """``(K, D, N)``: K1, and D1, N1 with their within-mode blocks scaled by ``ratio`` against the
    blocks coupling modes 1 and 2. At the mixed crossing (4/3, i/3) the signs of (D, N) of eq. (cf2)
    are (+, -) for ratio 0.05, (-, -) for 0.2 and (-, +) for 1 (the paper's matrices)."""

    def scaled(A):
        coupling = np.zeros_like(A)
        coupling[0:2, 2:4], coupling[2:4, 0:2] = A[0:2, 2:4], A[2:4, 0:2]
        return ratio * (A - coupling) + coupling

    return rotor6.K1, scaled(rotor6.D1), scaled(rotor6.N1)


FIG4A_CASES = {"a": (0.2, "D<0, N<0"), "b": (1.0, "D<0, N>0"), "c": (0.05, "D>0, N<0")}


def fig4a(n: int = 21, delta: float = 0.02, nu: float = 0.04):
    """Mixed signature at (4/3, i/3): the three sign combinations of (D, N) in eq. (cf2) — the
    surfaces ``Im lam`` (top) and ``Re lam`` (bottom) with EPs and cuts where they exist."""
    import matplotlib.pyplot as plt

    fig = plt.figure(figsize=(14, 9), layout="constrained")
    axes = [fig.add_subplot(2, 3, i + 1, projection="3d") for i in range(6)]
    data = {}
    for col, (letter, (ratio, text)) in enumerate(FIG4A_CASES.items()):
        K, D, N = mixed_signature_perturbation(ratio)
        fam = rotor6.family(K=K, D=D, N=N)
        signs = rotor6.cf2(*MIXED, delta, nu, K, D, N)[1:]
        data[letter] = _coffee_filter(
            fam,
            {"delta": delta, "nu": nu},
            *MIXED,
            0.12,
            0.12,
            n,
            f"{text}: Im λ",
            "Re λ",
            [axes[col], axes[col + 3]],
            [letter, letter],
        )
        data[letter].update(ratio=ratio, D=signs[0], N=signs[1], matrices=(K, D, N))
    return fig, data


# ------------------------------------------------------------------------------------------------------------ Fig. 4
def fig4(n: int = 31):
    """The shaft (e1): (b) four MacKay cones of ``Im lam`` (no damping or circulatory force), and the
    viaducts ``Re lam`` for (c) beta = 0.2 and (d) mu1 = 0.1, mu2 = 0.2."""
    fam = shaft.family()
    x, y = np.linspace(-3, 3, 2 * n - 1), np.linspace(-1, 1, n)
    cases = {
        "b": ({}, "imag", "MacKay cones Im λ"),
        "c": ({"beta": 0.2}, "real", "beta = 0.2: Re λ"),
        "d": ({"mu1": 0.1, "mu2": 0.2}, "real", "mu1, mu2 = 0.1, 0.2: Re λ"),
    }
    fig, axes = _figure(1, 3, (4.8, 4.4), "3d")
    data = {}
    for ax, (letter, (fixed, part, text)) in zip(axes, cases.items()):
        S = pf.eigenvalue_surfaces(fam, ("Omega", "kappa"), x, y, 0.0, fixed, sheets=4)
        data[letter] = {"surfaces": S, "fixed": fixed}
        pf.plot_surfaces(S, part, ax, cmap="Greys" if part == "real" else "viridis", alpha=0.6)
        _label(ax, letter, text)
    return fig, data


# ------------------------------------------------------------------------------------------------------------ Fig. 5
def _string_graph(d: float = 0.3, Omega_max: float = 0.99, cuts: bool = True):
    fam = string.family()
    return pf.singularity_graph(
        fam,
        ("Omega", "k"),
        {"d": d, "mu": 0.0},
        {"Omega": (0.0, Omega_max), "frequency": (0.0, 4.0)},
        cuts=cuts,
        labels=string.indices,
        cut_window={"Omega": (-0.05, 1.0), "k": (-1.0, 1.0)},
    )


def _is_n1(node) -> bool:
    """A DP with n = 1, epsilon = 1 (and m > 0, delta = -1): the paper's red nodes."""
    return node.get("n") == 1 and node.get("epsilon") == 1 and node.get("m", 0) > 0 and node.get("delta") == -1


def fig5(d: float = 0.3, graph=None):
    """The string: (a) the unperturbed Campbell diagram with the n = 1 nodes in red; (b) the butterfly
    of EPs in the (Omega, k) plane for d = 0.3 (located EPs as open circles, red for n = 1, eq. (s16)
    as crosses); (c) the cuts of ``Im lam`` and (d) of ``Re lam`` of the n = 1 EPs."""
    fam = string.family()
    cds = [
        pf.campbell(fam, "Omega", span, p_eval=np.linspace(*span, 100), window=(-0.5, 6.5))
        for span in ((0.0, 0.99), (1.0128, 1.5))
    ]  # the exact problem is singular at the critical speed 1. Above it the forward lines i n (1 + Omega) meet the
    # lines i m (1 - Omega), Omega - 1 apart with one eigenvector, wherever n (1 + Omega) / (Omega - 1) is an
    # integer (at 1.01 for every n): at 1.0128 it is 157.25 n, the start at least a quarter of their spacing away
    g = graph if graph is not None else _string_graph(d)
    fig, axes = _figure(1, 4, (4.2, 4.0))
    for cd in cds:
        pf.plot_campbell(cd, "imag", axes[0], marks=False, colours=["0.3"] * len(cd.branches))
    n1 = [n for n, a in g.nodes(data=True) if a["kind"] == "DP" and _is_n1(a)]
    for node in n1:
        a = g.nodes[node]
        axes[0].plot(a["params"]["Omega"], a["eigenvalue"].imag, "o", color="tab:red", ms=5)
    axes[0].set_ylim(0, 6.5)
    n1_eps = {v for u in n1 for _, v in g.out_edges(u)}
    pf.plot_plane(g, axes[1], kinds=(), where=lambda a: a["kind"] == "EP")
    for node in n1_eps:
        a = g.nodes[node]
        axes[1].plot(a["params"]["Omega"], a["params"]["k"], "o", mfc="white", mec="tab:red", ms=6, zorder=7)
    s16 = []
    for _, a in g.nodes(data=True):
        if a["kind"] == "DP" and a.get("n"):
            for Omega, k in string.exceptional_points(a["n"], a["m"], a["epsilon"], d):
                s16.append((Omega, k))
                axes[1].plot(Omega, k, "x", color="0.5", ms=4)
    for ax, part in ((axes[2], "Im"), (axes[3], "Re")):
        for u, _, a in g.edges(data=True):
            if a["kind"] in ("branch_cut", "ray") and a["coincide"] == part and u in n1_eps:
                ax.plot(a["params"]["Omega"], a["params"]["k"], color="k" if part == "Im" else "tab:red", lw=1.8)
        for node in n1_eps:
            a = g.nodes[node]
            ax.plot(a["params"]["Omega"], a["params"]["k"], "o", mfc="white", mec="k", ms=6, zorder=6)
        ax.set_xlabel("Omega")
        ax.set_ylabel("k")
        ax.set_xlim(0, 1)
        ax.set_ylim(-1, 1)
    for ax, letter, text in zip(
        axes, "abcd", ["unperturbed (s11)", f"EPs, d = {d}", "cuts of Im λ, n = 1", "cuts of Re λ, n = 1"]
    ):
        _label(ax, letter, text)
    return fig, {"campbell": cds, "graph": g, "n1_dps": n1, "n1_eps": sorted(n1_eps), "s16": s16}


# ------------------------------------------------------------------------------------------------------------ Fig. 6
def fig6(d: float = 0.3, n: int = 21):
    """String surfaces for d = 0.3, mu = 0: (a) the double coffee filter ``Im lam`` and (b) the viaduct
    ``Re lam`` near the definite crossing (n, m) = (1, 2); (c) intersecting ``Im lam`` and (d)
    separated ``Re lam`` near the mixed crossing (1, -2)."""
    fam = string.family()
    fig, axes = _figure(1, 4, (4.4, 4.2), "3d")
    data = {}
    for (m, letters), axs in zip(((2, "ab"), (-2, "cd")), (axes[:2], axes[2:])):
        node = string.crossing(1, 1, m, -1)
        assert node is not None  # (1, 1) and (m, -1) cross
        Omega0, omega0 = node
        x, y = _grid(Omega0, 0.06, n), np.linspace(-0.3, 0.3, n)
        start = (n // 2 + 1, n // 2 + 1)  # next to the DP; the pair continued there from the exact unperturbed one
        S = pf.eigenvalue_surfaces(
            fam,
            ("Omega", "k"),
            x,
            y,
            1j * omega0,
            {"d": d},
            start=start,
            pairs=_string_pair(fam, 1, 1, m, -1, x[start[0]], y[start[1]], d),
        )
        eps = []
        for Omega, k in string.exceptional_points(1, m, 1, d):
            ep = pf.locate_ep(
                fam, {"Omega": Omega, "k": k, "lambda": 1j * omega0 - d / (4 * np.pi)}, ("Omega", "k"), {"d": d}
            )
            if ep.success:
                eps.append(ep)
        cuts = [
            c
            for ep in eps
            for c in pf.branch_cuts(fam, ep, ("Omega", "k"), {"Omega": (x[0], x[-1]), "k": (y[0], y[-1])}, others=eps)
        ]
        data[m] = {"surfaces": S, "eps": eps, "cuts": cuts, "crossing": (Omega0, omega0)}
        for part, ax, letter in zip(("imag", "real"), axs, letters):
            pf.plot_surfaces(S, part, ax, eps, cuts, cmap="Greys" if part == "real" else "viridis")
            _label(ax, letter, f"(1, {m}): {'Im' if part == 'imag' else 'Re'} λ")
    return fig, data


def _string_pair(fam, n, eps, m, delta, Omega, k, d):
    """The eigenpairs of the branches ``(n, eps)`` and ``(m, delta)`` at ``(Omega, k, d)``, continued in
    ``k`` and then ``d`` from the exact unperturbed eigenvalues ``i n (1 + eps Omega)`` (s11)."""
    from pathfollow.starts import initial_eigenpairs

    pairs = []
    for lam0 in (string.unperturbed_eigenvalue(n, eps, Omega), string.unperturbed_eigenvalue(m, delta, Omega)):
        lam, U = initial_eigenpairs(fam, {"Omega": Omega, "k": 0.0, "d": 0.0, "mu": 0.0})
        i = int(np.argmin(np.abs(lam - lam0)))
        b = pf.follow_eigenvalue(fam, "k", (0.0, k), lam[i], U[:, i], {"Omega": Omega}) if k else None
        z, u = (b.eigenvalue[-1], b.eigenvector[-1]) if b is not None else (lam[i], U[:, i])
        b = pf.follow_eigenvalue(fam, "d", (0.0, d), z, u, {"Omega": Omega, "k": k})
        pairs.append((b.eigenvalue[-1], b.eigenvector[-1]))
    return pairs


# ------------------------------------------------------------------------------------------------------------ Fig. 7
def fig7(d: float = 0.3, k: float = 0.05, graph=None):
    """The complex plane: the n = 1, epsilon = 1 DPs (red dots) and their EPs (open circles) for
    d = 0.3, eq. (s18) as crosses, and the trajectories ``lam(Omega)`` for k = 0.05."""
    fam = string.family()
    g = graph if graph is not None else _string_graph(d, cuts=False)
    cd = pf.campbell(fam, "Omega", (0.0, 0.99), {"k": k, "d": d}, p_eval=np.linspace(0, 0.99, 199), window=(0.5, 6.5))
    fig, (ax,) = _figure(1, 1, (6, 5))
    pf.plot_trajectories(cd, ax, colours=["0.4"] * len(cd.branches))
    n1 = [n for n, a in g.nodes(data=True) if a["kind"] == "DP" and _is_n1(a)]
    eps = [g.nodes[v] for u in n1 for _, v in g.out_edges(u)]
    pf.plot_trajectories([], ax, [g.nodes[u] for u in n1] + eps)
    s18: list[complex] = []
    for u in n1:
        s18.extend(string.ep_eigenvalues(1, g.nodes[u]["m"], d))
    ax.plot(np.real(s18), np.imag(s18), "x", color="tab:blue", ms=5)
    ax.set_xlim(-0.12, 0.04)
    ax.set_ylim(0.9, 2.1)
    _label(ax, "", f"d = {d}, trajectories for k = {k}")
    return fig, {"campbell": cd, "graph": g, "n1_dps": n1, "eps": eps, "s18": s18}


FIGURES = {
    "fig1_campbell": fig1,
    "fig2_mackay_cones": fig2,
    "fig3_coffee_filter_viaduct": fig3,
    "fig4a_mixed_signature": fig4a,
    "fig4_shaft": fig4,
    "fig5_string": fig5,
    "fig6_string_surfaces": fig6,
    "fig7_complex_plane": fig7,
}


def graphs(progress: bool | None = None) -> dict:
    """One singularity graph per model (:data:`MODELS`)."""
    out = {}
    for name, m in MODELS.items():
        out[name] = pf.singularity_graph(
            m["family"](), m["plane"], m["fixed"], m["window"], labels=m["labels"], progress=progress
        )
    return out


def summary_rows(graph, model: str) -> list[str]:
    """A fixed-width table of the graph's DPs and EPs with their coordinates."""
    px, py = graph.graph["plane"]
    rows = [f"{'model':<8}{'node':<7}{'kind':<5}{px:>14}{py:>14}{'Re lam':>14}{'Im lam':>14}  parent / note"]
    for node, a in graph.nodes(data=True):
        parent = next((u for u, _ in graph.in_edges(node)), "") if a["kind"] == "EP" else ""
        note = a.get("signature", "") if a["kind"] == "DP" else (parent or ("flagged" if a.get("flagged") else ""))
        rows.append(
            f"{model:<8}{node:<7}{a['kind']:<5}{a['params'][px]:>14.8f}{a['params'].get(py, 0.0):>14.8f}"
            f"{a['eigenvalue'].real:>14.8f}{a['eigenvalue'].imag:>14.8f}  {note}"
        )
    return rows
