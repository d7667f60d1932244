"""Figures: Campbell and decay-rate diagrams, eigenvalue surfaces, the parameter plane, complex-plane trajectories.

Every function draws into a given matplotlib ``Axes`` (or makes one) and returns it, so
figures compose into panels. DPs are filled dots, EPs open circles, branch cuts bold lines:
the paper's conventions.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from .errors import InvalidInputError

__all__ = ["plot_campbell", "plot_surfaces", "plot_plane", "plot_trajectories"]

_PART = {"imag": (np.imag, "Im λ"), "real": (np.real, "Re λ")}
_CUT_STYLE = {"Im": {"color": "k", "lw": 2.5}, "Re": {"color": "tab:red", "lw": 2.5}}


def _part(part: str):
    if part not in _PART:
        raise InvalidInputError(f"part must be 'imag' or 'real', got {part!r}")
    return _PART[part]


def _axes(ax, projection=None):
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    return plt.figure(figsize=(6, 5)).add_subplot(projection=projection)


def plot_campbell(
    diagram,
    part: str = "imag",
    ax=None,
    frequencies: str = "positive",
    marks: bool = True,
    colours: Sequence | None = None,
    **line,
):
    """One panel of a Campbell diagram: ``Im lam`` (``part="imag"``) or the decay rates ``Re lam``
    (see :meth:`pathfollow.CampbellDiagram.panel`).

    Examples
    --------
    The decay rates ``Re lam`` of the rotor under the perturbation of Fig. 1 (d)-(f):

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> cd = pf.campbell(rotor6.family(), "Omega", (0.0, 3.0), fixed=rotor6.FIG1, p_eval=np.linspace(0.0, 3.0, 31))
    >>> ax = pf.plot_campbell(cd, "real")
    >>> ax.get_xlabel()
    'Omega'
    """
    _part(part)
    return diagram.panel(part, _axes(ax), frequencies, marks, colours, **line)


def plot_surfaces(
    surfaces,
    part: str = "imag",
    ax=None,
    eps: Iterable = (),
    cuts: Iterable = (),
    cmap: str = "viridis",
    alpha: float = 0.75,
    sort: bool = True,
):
    """The sheets of :class:`pathfollow.EigenvalueSurfaces` as 3-D surfaces of ``Im lam`` or ``Re lam``
    over the plane, with EPs (``ExceptionalPoint`` or singularity-graph node dicts) as open circles
    and branch cuts (``BranchCut`` or graph edge dicts) as bold lines on the surface.

    ``sort`` draws the plotted part sorted pointwise: the same surfaces as a set, without the
    walls a continued sheet shows where its identity changes across a branch cut.

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> fam = rotor6.family()
    >>> eps = pf.find_eps(fam, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                   {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)})
    >>> s = pf.eigenvalue_surfaces(fam, ("Omega", "kappa"), np.linspace(0.6, 0.74, 8), np.linspace(-0.03, 0.03, 7),
    ...                                                   eps[0].eigenvalue, {"delta": 0.01, "nu": 0.02})
    >>> ax = pf.plot_surfaces(s, "imag", eps=eps)      # the coffee filter of Fig. 3, in Im lam
    >>> ax.name
    '3d'
    """
    f, label = _part(part)
    ax = _axes(ax, "3d")
    X, Y = np.meshgrid(surfaces.x, surfaces.y)
    Z = f(surfaces.eigenvalues)
    if sort:
        Z = np.sort(Z, axis=2)
    for s in range(Z.shape[2]):
        ax.plot_surface(X, Y, Z[:, :, s], cmap=cmap, alpha=alpha, linewidth=0, antialiased=True)
    px, py = surfaces.plane
    for ep in eps:
        params, lam = (ep["params"], ep["eigenvalue"]) if isinstance(ep, dict) else (ep.params, ep.eigenvalue)
        ax.scatter(
            [params[px]], [params[py]], [f(lam)], s=40, facecolors="white", edgecolors="k", depthshade=False, zorder=10
        )
    for cut in cuts:
        coincide, params, lams = (
            (cut["coincide"], cut["params"], cut["eigenvalues"])
            if isinstance(cut, dict)
            else (cut.coincide, cut.params, cut.eigenvalues)
        )
        if len(lams):
            ax.plot(params[px], params[py], f(lams[:, 0]), zorder=9, **_CUT_STYLE[coincide])
    ax.set_xlabel(px)
    ax.set_ylabel(py)
    ax.set_zlabel(label)
    return ax


def plot_plane(
    graph, ax=None, kinds: Sequence[str] = ("branch_cut", "ray", "stability_boundary"), where=None, boundary=None
):
    """The parameter plane of a singularity graph: DPs (dots), EPs (open circles), the projections
    of the branch cuts (black: imaginary parts coincide, red: real parts) and the stability boundary's
    edges (purple; dashed for divergence). ``where(node_attrs)`` selects the nodes drawn (default all);
    with a ``boundary`` (:func:`~pathfollow.stability_boundary`) the plane is shaded by the number of
    eigenvalues with ``Re lam > 0`` first (:func:`plot_stability`).

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> g = pf.singularity_graph(rotor6.family(), ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                          {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)}, labels=rotor6.indices)
    >>> ax = pf.plot_plane(g)
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('Omega', 'kappa')
    """
    ax = _axes(ax)
    if boundary is not None:
        plot_stability(boundary, ax)
    px, py = graph.graph["plane"]
    keep = {n for n, a in graph.nodes(data=True) if where is None or where(a)}
    for u, _, a in graph.edges(data=True):
        if a["kind"] not in kinds or u not in keep or not len(a["params"][px]):
            continue
        if a["kind"] == "stability_boundary":
            ax.plot(
                a["params"][px],
                a["params"][py],
                color="tab:purple",
                lw=1.4,
                ls="--" if a.get("boundary") == "divergence" else "-",
            )
        else:
            ax.plot(a["params"][px], a["params"][py], **{**_CUT_STYLE[a["coincide"]], "lw": 1.8})
    for n in keep:
        a = graph.nodes[n]
        x, y = a["params"][px], a["params"].get(py, 0.0)
        if a["kind"] == "DP":
            ax.plot(x, y, "o", color="tab:red", ms=5, zorder=5)
        else:
            ax.plot(x, y, "o", mfc="white", mec="k", ms=6, zorder=6)
    ax.set_xlabel(px)
    ax.set_ylabel(py)
    return ax


def plot_rotor_campbell(diagram, speed: str = "rpm", frequency: str = "Hz", whirl=None, harmonics=(1,), fig=None):
    """A rotordynamicist's Campbell diagram of a diagram over the speed (in rad/s): frequencies ``Im lam > 0``
    against the speed in the chosen units (``speed``, ``frequency``: "rad/s", "rpm" or "Hz"), forward whirls
    solid blue, backward dashed red, mixed grey (``whirl``: the ``(x, y)`` DOF pairs of the nodes, see
    :meth:`EigenBranch.whirl`; without it every branch is black), the excitation lines ``h x`` speed for each
    of ``harmonics`` with the critical speeds on them marked, and the logarithmic decrements below.

    Examples
    --------
    The first example rotor of Friswell et al. (:mod:`problems.fe_rotor`, on three shaft elements) up to
    4000 rev/min, its four lowest modes with their whirl:

    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import fe_rotor
    >>> rotor = fe_rotor.friswell_5_9_1(n_elements=3)
    >>> speeds = pf.units.to_rad_per_s(np.linspace(0.0, 4000.0, 9), "rpm")
    >>> cd = pf.campbell(rotor.family(sparse=False), "Omega", (0.0, speeds[-1]), p_eval=speeds, n_modes=4)
    >>> sorted(str(branch.whirl(rotor.lateral_pairs)[-1]) for branch in cd.branches)
    ['backward', 'backward', 'forward', 'forward']
    >>> fig = pf.plot_rotor_campbell(cd, whirl=rotor.lateral_pairs)
    >>> len(fig.axes)                                  # frequencies, and the log decrements below
    2
    """
    import matplotlib.pyplot as plt

    from .units import from_rad_per_s

    fig = fig or plt.figure(figsize=(7, 7))
    top, bottom = fig.subplots(2, 1, sharex=True, gridspec_kw={"height_ratios": (2, 1)})
    styles: dict[str, dict[str, Any]] = {
        "forward": dict(color="tab:blue", ls="-"),
        "backward": dict(color="tab:red", ls="--"),
        "mixed": dict(color="grey", ls="-."),
        "": dict(color="k", ls=":"),
    }
    for b in diagram.branches:
        if not np.any(b.eigenvalue.imag > 0):
            continue
        x, f = from_rad_per_s(b.p, speed), from_rad_per_s(b.eigenvalue.imag, frequency)
        kinds = b.whirl(whirl) if whirl is not None else np.full(len(b.p), None)
        # one line per stretch of one whirl direction
        cuts = [0, *np.flatnonzero(kinds[1:] != kinds[:-1]) + 1, len(b.p)]
        for a, c in zip(cuts[:-1], cuts[1:]):
            style = styles.get(kinds[a], dict(color="k", ls="-"))
            top.plot(x[a : min(c + 1, len(x))], f[a : min(c + 1, len(x))], lw=1.3, **style)
            bottom.plot(x[a : min(c + 1, len(x))], b.log_decrement[a : min(c + 1, len(x))], lw=1.0, **style)
    lo, hi = min(diagram.span), max(diagram.span)
    for h in harmonics:
        top.plot(
            from_rad_per_s([lo, hi], speed),
            from_rad_per_s(np.array([lo, hi]) * h, frequency),
            color="k",
            lw=0.7,
            label=f"{h:g}x",
        )
    for c in diagram.critical_speeds(harmonics):
        top.plot(
            from_rad_per_s(c.p, speed),
            from_rad_per_s(c.eigenvalue.imag, frequency),
            "o",
            mfc="white",
            mec="k",
            ms=5,
            zorder=5,
        )
    top.set_ylim(bottom=0)
    top.set_ylabel(f"frequency ({frequency})")
    bottom.axhline(0, color="grey", lw=0.5)
    bottom.set_ylabel("log decrement")
    bottom.set_xlabel(f"speed ({speed})")
    if whirl is not None:
        from matplotlib.lines import Line2D

        top.legend(
            [Line2D([], [], **styles[k]) for k in ("forward", "backward", "mixed")],
            ["forward", "backward", "mixed"],
            loc="upper left",
            fontsize=8,
        )
    return fig


def plot_stability(boundary, ax=None):
    """A :class:`~pathfollow.StabilityBoundary`: the plane shaded by the number of eigenvalues with
    ``Re lam > 0`` (white: stable), flutter curves solid, divergence curves dashed, EPs as open circles,
    crossings of curves as crosses.

    Examples
    --------
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> sb = pf.stability_boundary(rotor6.family(), ("Omega", "kappa"), None,
    ...                            {"Omega": (0.8, 1.2), "kappa": (-0.1, 0.1)},
    ...                           grid=(9, 5))
    >>> ax = pf.plot_stability(sb)
    >>> ax.get_xlabel(), ax.get_ylabel()
    ('Omega', 'kappa')
    """
    import matplotlib.pyplot as plt

    ax = _axes(ax)
    xs, ys, counts = boundary.grid
    top = max(int(counts.max()), 1)
    mesh = ax.pcolormesh(
        xs, ys, counts, shading="nearest", cmap=plt.get_cmap("Greys", top + 1), vmin=-0.5, vmax=top + 0.5, alpha=0.45
    )
    plt.colorbar(mesh, ax=ax, ticks=range(top + 1), label="eigenvalues with Re > 0")
    px, py = boundary.plane
    for c in boundary.curves:
        ax.plot(c.params[px], c.params[py], "-" if c.kind == "flutter" else "--", color="tab:red", lw=1.6)
        for q in c.special_points:
            if q.kind == "exceptional_point":
                ax.plot(q.params[px], q.params[py], "o", mfc="white", mec="k", ms=6, zorder=6)
            elif q.kind == "intersection":
                ax.plot(q.params[px], q.params[py], "x", color="k", ms=6, zorder=6)
    ax.set_xlabel(px)
    ax.set_ylabel(py)
    return ax


def plot_trajectories(branches, ax=None, points: Iterable = (), colours: Sequence | None = None, **line):
    """Eigenvalue trajectories ``lam(p)`` in the complex plane (``Re lam`` across, ``Im lam`` up) for
    branches (``EigenBranch`` or a ``CampbellDiagram``), with ``points`` (DPs as dots, EPs as open
    circles: objects or graph node dicts with ``kind``/``eigenvalue``).

    Examples
    --------
    >>> import numpy as np
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> cd = pf.campbell(rotor6.family(), "Omega", (0.0, 3.0), fixed=rotor6.FIG1, p_eval=np.linspace(0.0, 3.0, 31))
    >>> ax = pf.plot_trajectories(cd, points=cd.exceptional_points)
    >>> len(ax.lines) >= len(cd.branches)
    True
    """
    import matplotlib.pyplot as plt

    ax = _axes(ax)
    branches = getattr(branches, "branches", branches)
    cmap = plt.get_cmap("tab20")
    for i, b in enumerate(branches):
        ax.plot(
            b.eigenvalue.real,
            b.eigenvalue.imag,
            color=colours[i] if colours is not None else cmap(i % 20),
            **{"lw": 1.0, **line},
        )
    for q in points:
        kind = q["kind"] if isinstance(q, dict) else ("EP" if hasattr(q, "generalized_eigenvector") else "DP")
        lam = q["eigenvalue"] if isinstance(q, dict) else q.eigenvalue
        if kind == "DP":
            ax.plot(lam.real, lam.imag, "o", color="tab:red", ms=5, zorder=5)
        else:
            ax.plot(lam.real, lam.imag, "o", mfc="white", mec="k", ms=6, zorder=6)
    ax.set_xlabel("Re λ")
    ax.set_ylabel("Im λ")
    return ax
