"""The singularity graph: DPs, the EPs they unfold to, and the branch cuts and EP curves joining them."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import networkx as nx
import numpy as np

from .branchcuts import branch_cuts
from .epcurves import track_ep
from .epsearch import DiabolicalPoint, EPSearch, find_eps
from .errors import InvalidInputError
from .families import Family
from .progress import progress_bar

__all__ = ["singularity_graph", "add_stability_boundary"]


def _ep_attributes(ep) -> dict[str, Any]:
    return {
        "kind": "EP",
        "params": dict(ep.params),
        "eigenvalue": complex(ep.eigenvalue),
        "residual": float(ep.residual),
        "iterations": int(ep.iterations),
        "geometric_gap": float(ep.geometric_gap),
        "found_by": ep.found_by,
        "splitting": {k: complex(v) for k, v in ep.splitting.items()},
        "status": ep.status,
    }


def singularity_graph(
    family: Family,
    plane: tuple[str, str],
    fixed: Mapping[str, float] | None = None,
    window: Mapping[str, tuple[float, float]] | None = None,
    *,
    cuts: bool = True,
    cut_window: Mapping[str, tuple[float, float]] | None = None,
    track: tuple[str, float] | None = None,
    labels: Callable[[DiabolicalPoint], Mapping[str, Any]] | None = None,
    search: EPSearch | None = None,
    boundary=None,
    progress: bool | None = None,
    **find_options: Any,
) -> nx.MultiDiGraph:
    """The DPs of the base family in ``window``, their EPs in ``plane`` and how they connect.

    Parameters
    ----------
    family, plane, fixed, window
        As for :func:`pathfollow.find_eps` (``window = {plane[0]: (a, b), "frequency": (f0, f1)}``).
    cuts : bool
        Continue the two branch cuts of every EP (:func:`pathfollow.branch_cuts`).
    cut_window : mapping, optional
        The box in ``plane`` the cuts are followed in; a cut leaving it is a ray. Default: the
        window's ``plane[0]`` range widened to hold every EP (10 % margin), and twice the EPs'
        ``plane[1]`` extent.
    track : (str, float), optional
        ``(param, end)``: trace every EP's curve in a third parameter down to ``end``
        (:func:`pathfollow.track_ep`), e.g. ``("d", 0.0)``.
    labels : callable, optional
        ``labels(dp) -> dict`` of model indices stored on the DP node (``problems.rotor6.indices``
        gives s, t, alpha, beta, epsilon, sigma; ``problems.string.indices`` n, m, epsilon, delta).
    search : EPSearch, optional
        A result of :func:`pathfollow.find_eps` to reuse instead of searching again (``window`` may then
        be omitted: the search's range of ``plane[0]`` is used).
    boundary : StabilityBoundary, optional
        A result of :func:`pathfollow.stability_boundary` in the same plane: its curves become
        "stability_boundary" edges (:func:`add_stability_boundary`).
    progress : bool, optional
        Progress bars on stderr for the EP search and the branch cuts (default: only when
        stderr is a terminal; False: never).

    Returns
    -------
    networkx.MultiDiGraph
        Nodes "DP0", "DP1", ... and "EP0", ... with ``kind`` "DP" or "EP" and their data;
        edges of ``kind`` "unfolds_to" (DP -> EP), "branch_cut" (EP -> EP, a segment with
        ``coincide`` "Im" or "Re"), "ray" (a self-loop: an outward cut leaving ``cut_window``)
        "ep_curve" (EP -> DP where the tracked curve ends at a DP, else a self-loop) and, with
        ``boundary``, "stability_boundary".
        Curves carry their points (``params`` dict of arrays, ``eigenvalues``) and ``status``.
        Graph attributes: ``plane``, ``fixed``, ``base``, ``window``.

    Examples
    --------
    The rotor's DP at Omega = 2/3 (indices s, t, ... of eq. p5), the two EPs unfolding from
    it, the branch cut joining them and the two rays leaving them:

    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> g = pf.singularity_graph(rotor6.family(), ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                          {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)}, labels=rotor6.indices)
    >>> sorted(g.nodes(data="kind"))
    [('DP0', 'DP'), ('EP0', 'EP'), ('EP1', 'EP')]
    >>> sorted((u, v, kind) for u, v, kind in g.edges(data="kind"))
    [('DP0', 'EP0', 'unfolds_to'), ('DP0', 'EP1', 'unfolds_to'), ('EP0', 'EP0', 'ray'), ('EP0', 'EP1', 'branch_cut'),
     ('EP1', 'EP1', 'ray')]
    >>> {k: g.nodes["DP0"][k] for k in ("s", "t", "signature")}
    {'s': 1, 't': 2, 'signature': 'definite'}
    """
    if track is not None and (track[0] in plane or track[0] not in family.params):
        raise InvalidInputError(
            f"track must name a parameter of the family outside the plane {tuple(plane)}, got {track[0]!r}"
        )
    if search is None:
        search = find_eps(family, plane, fixed, window, progress=progress, **find_options)
    plane = tuple(search.plane)
    g = nx.MultiDiGraph(
        plane=list(plane),
        fixed=dict(search.fixed),
        base=dict(search.base),
        window={k: list(v) for k, v in (window or {}).items()},
    )
    dp_ids, ep_ids = {}, {}
    for i, dp in enumerate(search.diabolical_points):
        dp_ids[id(dp)] = node = f"DP{i}"
        g.add_node(
            node,
            kind="DP",
            params=dict(dp.params),
            eigenvalue=complex(dp.eigenvalue),
            branches=list(dp.branches),
            krein=[0 if k is None else int(k) for k in dp.krein],
            signature=dp.signature or "",
            note=dp.note,
            status=dp.status,
            **dict(labels(dp) if labels else {}),
        )
    for j, ep in enumerate([*search, *search.flagged]):
        ep_ids[id(ep)] = node = f"EP{j}"
        g.add_node(node, flagged=ep.parent is None, **_ep_attributes(ep))
        if ep.parent is not None:
            g.add_edge(dp_ids[id(ep.parent)], node, key="unfolds_to", kind="unfolds_to")
    eps = list(search)
    if cuts and eps:
        _add_cuts(g, family, search, eps, ep_ids, window, cut_window, progress)
    if track is not None:
        _add_ep_curves(g, family, eps, ep_ids, dp_ids, track)
    return add_stability_boundary(g, boundary) if boundary is not None else g


def _add_cuts(g, family, search, eps, ep_ids, window, cut_window, progress) -> None:
    """The branch cuts of every EP: an edge to the EP a segment ends at (once), a loop for a ray."""
    plane = tuple(search.plane)
    if cut_window is None:  # the window and every EP, with a margin
        xs, ys = ([ep.params[k] for ep in eps] for k in plane)
        lo, hi = window[plane[0]] if window and plane[0] in window else search.campbell.span
        a, b = min(*xs, lo), max(*xs, hi)
        span = max(abs(y) for y in ys) or 1.0
        cut_window = {plane[0]: (a - 0.1 * (b - a), b + 0.1 * (b - a)), plane[1]: (-2 * span, 2 * span)}
    for ep in progress_bar(eps, desc="branch cuts", unit="EP", progress=progress):
        for cut in branch_cuts(family, ep, plane, cut_window, others=eps):
            a = ep_ids[id(ep)]
            b = ep_ids[id(cut.end)] if cut.end is not None else a
            key = f"{cut.kind}_{cut.coincide}"
            if cut.kind == "segment" and (g.has_edge(b, a, key) or g.has_edge(a, b, key)):
                continue  # the same segment, found from its other end
            g.add_edge(
                a,
                b,
                key=key,
                kind="branch_cut" if cut.kind == "segment" else "ray",
                coincide=cut.coincide,
                params={k: np.asarray(v) for k, v in cut.params.items()},
                eigenvalues=np.asarray(cut.eigenvalues),
                status=cut.status,
                message=cut.message,
            )


def _add_ep_curves(g, family, eps, ep_ids, dp_ids, track) -> None:
    """Each EP's curve in ``track = (param, end)``: an edge to its parent DP where it ends there, else a loop."""
    param, end = track
    for ep in eps:
        curve = track_ep(family, ep, param, (ep.params[param], float(end)))
        a = ep_ids[id(ep)]
        target = a
        # it ends at its parent when it reaches the DP's coordinates
        if curve.status == "dp" and curve.endpoint is not None and ep.parent is not None:
            gap = max(abs(curve.endpoint[k] - ep.parent.params[k]) for k in curve.endpoint)
            target = dp_ids[id(ep.parent)] if gap <= 1e-3 * (1 + max(abs(v) for v in curve.endpoint.values())) else a
        g.add_edge(
            a,
            target,
            key=f"ep_curve_{param}",
            kind="ep_curve",
            param=param,
            params={k: np.asarray(v) for k, v in curve.params.items()},
            eigenvalues=np.asarray(curve.eigenvalue),
            status=curve.status,
            message=curve.message,
        )


def add_stability_boundary(g: nx.MultiDiGraph, boundary, tol: float = 1e-6) -> nx.MultiDiGraph:
    """Add the curves of a :class:`~pathfollow.StabilityBoundary` to a singularity graph (in place).

    Every EP and DP of the boundary (its curves' "exceptional_point" and "diabolical_point" points)
    is matched to a node of ``g`` in the same place (``tol`` times the window's size; the DP a
    Krein-collision curve ends at is located only to a few per cent, so DPs match within 5 %) or
    added as a new node (``source="stability_boundary"``); existing EP and DP nodes that a curve
    passes through count too. Each curve becomes edges of ``kind`` "stability_boundary" between the
    consecutive nodes along it (a self-loop where it connects one node to the window), carrying
    ``boundary`` ("flutter" or "divergence"), ``mode``, its points (``params``, ``eigenvalues``) and ``status``.

    Examples
    --------
    A flutter and a divergence curve of the damped rotor meeting at an EP, added to an empty graph:

    >>> import networkx as nx
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> sb = pf.stability_boundary(rotor6.family(), ("Omega", "kappa"), {"delta": 0.1, "nu": 0.2},
    ...                            {"Omega": (1.35, 1.5), "kappa": (0.15, 0.3)}, grid=(5, 5))
    >>> g = pf.add_stability_boundary(nx.MultiDiGraph(), sb)
    >>> sorted(d["boundary"] for *_, d in g.edges(data=True))
    ['divergence', 'flutter']
    >>> {a["kind"] for _, a in g.nodes(data=True)}, {a["source"] for _, a in g.nodes(data=True)}
    ({'EP'}, {'stability_boundary'})
    """
    plane = tuple(boundary.plane)
    if tuple(g.graph.setdefault("plane", list(plane))) != plane:
        raise InvalidInputError(f"the graph's plane {tuple(g.graph['plane'])} is not the boundary's {plane}")
    size = max(hi - lo for lo, hi in boundary.window.values())
    nodes = [(n, a) for n, a in g.nodes(data=True) if a.get("kind") in ("EP", "DP")]

    def distance(params, a):
        return max(abs(float(params[k]) - float(a["params"].get(k, 0.0))) for k in plane)

    for ci, curve in enumerate(boundary.curves):
        X = np.column_stack([curve.params[k] for k in plane])
        stops: list[tuple[int, str]] = []
        for q in curve.special_points:
            if q.kind not in ("exceptional_point", "diabolical_point"):
                continue
            kind = "EP" if q.kind == "exceptional_point" else "DP"
            reach = tol * size if q.exact else 0.05 * size
            match = [n for n, a in nodes if a["kind"] == kind and distance(q.params, a) <= reach]
            if match:
                node = match[0]
            else:
                node = f"SB{ci}_{len(stops)}"
                g.add_node(
                    node,
                    kind=kind,
                    params={k: float(v) for k, v in q.params.items()},
                    eigenvalue=complex(q.eigenvalue),
                    source="stability_boundary",
                )
                nodes.append((node, g.nodes[node]))
            stops.append((q.index, node))
        for n, a in nodes:  # nodes the curve passes through
            d = np.max(np.abs(X - np.array([a["params"].get(k, 0.0) for k in plane])), axis=1)
            k = int(np.argmin(d))
            if d[k] <= tol * size and all(node != n for _, node in stops):
                stops.append((k, n))
        stops.sort()
        pairs = list(zip(stops[:-1], stops[1:])) if len(stops) > 1 else [(stops[0], stops[0])] if stops else []
        for (i, a), (j, b) in pairs:
            rows = slice(None) if a == b and len(stops) == 1 else slice(i, j + 1)
            g.add_edge(
                a,
                b,
                key=f"stability_boundary_{ci}_{i}",
                kind="stability_boundary",
                boundary=curve.kind,
                mode=curve.mode,
                params={k: np.asarray(curve.params[k][rows]) for k in plane},
                eigenvalues=np.asarray(curve.eigenvalue[rows]),
                status=curve.status,
                message=curve.message,
            )
    return g
