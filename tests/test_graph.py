"""Singularity graphs: their content against the paper's formulas, and exact file round trips."""

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pathfollow as pf
from problems import rotor6, string


def same(a, b) -> bool:
    """Deep equality with arrays compared by value, dtype and shape, and types kept."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return (
            isinstance(a, np.ndarray)
            and isinstance(b, np.ndarray)
            and a.dtype == b.dtype
            and a.shape == b.shape
            and np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")
        )
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    return a == b and (type(a) is type(b) or isinstance(a, np.generic))


def same_graph(g, h) -> bool:
    return (
        type(g) is type(h)
        and same(dict(g.graph), dict(h.graph))
        and list(g.nodes) == list(h.nodes)
        and all(same(dict(g.nodes[n]), dict(h.nodes[n])) for n in g.nodes)
        and sorted(map(repr, g.edges(keys=True))) == sorted(map(repr, h.edges(keys=True)))
        and all(same(dict(a), dict(h.edges[u, v, k])) for u, v, k, a in g.edges(keys=True, data=True))
    )


@pytest.fixture(scope="module")
def rotor_graph():
    fam = rotor6.family()
    fixed = {"delta": 0.01, "nu": 0.02}
    return (
        fam,
        fixed,
        pf.singularity_graph(
            fam, ("Omega", "kappa"), fixed, {"Omega": (0, 0.7), "frequency": (0, 2)}, labels=rotor6.indices
        ),
    )


def test_rotor_graph_links_each_dp_to_its_cf1_eps_and_their_cuts(rotor_graph):
    fam, fixed, g = rotor_graph
    dps = [n for n, a in g.nodes(data=True) if a["kind"] == "DP"]
    eps = [n for n, a in g.nodes(data=True) if a["kind"] == "EP"]
    assert all(a["kind"] in ("DP", "EP") for _, a in g.nodes(data=True))
    assert len(dps) == 2 and len(eps) == 4  # the doublet i at rest and the crossing at Omega = 2/3, 5i/3
    for dp in dps:
        a = g.nodes[dp]
        b1 = rotor6.UnperturbedBranch(a["s"], a["alpha"], a["epsilon"], [1.0, 3.0, 6.0][a["s"] - 1])
        b2 = rotor6.UnperturbedBranch(a["t"], a["beta"], a["sigma"], [1.0, 3.0, 6.0][a["t"] - 1])
        Omega0, omega0 = rotor6.crossing(b1, b2)
        assert abs(a["params"]["Omega"] - Omega0) <= 1e-9 and abs(a["eigenvalue"] - 1j * omega0) <= 1e-9
        assert a["signature"] == ("definite" if a["alpha"] * a["beta"] > 0 else "mixed")
        children = [v for _, v, k in g.out_edges(dp, keys=True) if k == "unfolds_to"]
        paper = rotor6.exceptional_points(b1, b2, **fixed)
        assert len(children) == len(paper) == 2
        for v in children:
            ep = g.nodes[v]
            assert ep["residual"] <= 1e-10
            err = min(abs(ep["params"]["Omega"] - O) + abs(ep["params"]["kappa"] - k) for O, k in paper)
            assert err <= 0.05 * max(abs(k) for _, k in paper)  # first order at 1 % of the Fig. 1 perturbation
        # definite crossings: the Im cut (coffee filter) joins the pair, the Re cuts (viaduct) are rays
        segments = [(u, v) for u, v, a in g.edges(data=True) if a["kind"] == "branch_cut" and {u, v} == set(children)]
        assert len(segments) == 1 and g.edges[segments[0][0], segments[0][1], "segment_Im"]["coincide"] == "Im"
        rays = [a for u, v, a in g.edges(data=True) if a["kind"] == "ray" and u in children]
        assert sorted(a["coincide"] for a in rays) == ["Re", "Re"] and all(a["status"] == "completed" for a in rays)


@pytest.mark.parametrize("suffix", [".json", ".graphml"])
def test_graph_files_round_trip_exactly(rotor_graph, tmp_path, suffix):
    g = rotor_graph[2]
    pf.write_graph(g, tmp_path / f"g{suffix}")
    h = pf.read_graph(tmp_path / f"g{suffix}")
    assert same_graph(g, h)
    edge = next(a for *_, a in h.edges(data=True) if a["kind"] == "branch_cut")
    assert edge["eigenvalues"].dtype == complex and edge["eigenvalues"].ndim == 2


def test_string_graph_tracks_ep_curves_back_to_their_parent_dps(tmp_path):
    fam = string.family()
    g = pf.singularity_graph(
        fam,
        ("Omega", "k"),
        {"d": 0.1},
        {"Omega": (0.3, 0.4), "frequency": (1, 2)},
        cuts=False,
        track=("d", 0.0),
        labels=string.indices,
    )
    (dp,) = [n for n, a in g.nodes(data=True) if a["kind"] == "DP"]
    assert {k: g.nodes[dp][k] for k in ("n", "epsilon", "m", "delta")} == {"n": 1, "epsilon": 1, "m": 2, "delta": -1}
    curves = [(u, v, a) for u, v, a in g.edges(data=True) if a["kind"] == "ep_curve"]
    assert len(curves) == 2 and all(v == dp and a["status"] == "dp" for _, v, a in curves)
    for _, _, a in curves:
        assert a["params"]["d"][0] == pytest.approx(0.1) and a["params"]["d"][-1] < 0.01
    pf.write_graph(g, tmp_path / "s.graphml")
    assert same_graph(g, pf.read_graph(tmp_path / "s.graphml"))


values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(2**62), 2**62)
    | st.floats(allow_nan=False)
    | st.text(max_size=8)
    | st.complex_numbers(allow_nan=False)
    | hnp.arrays(
        st.sampled_from([np.float64, np.complex128, np.int64, np.bool_]),
        hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=3),
    ),
    lambda inner: (
        st.lists(inner, max_size=3)
        | st.tuples(inner, inner)
        | st.dictionaries(st.text(max_size=5), inner, max_size=3)
        | st.dictionaries(st.integers(), inner, max_size=2)
    ),
    max_leaves=8,
)


@settings(max_examples=60, deadline=None)
@given(node=values, edge=values, graph=values, name=st.text(min_size=1, max_size=6))
def test_any_attribute_round_trips(tmp_path_factory, node, edge, graph, name):
    g = nx.MultiDiGraph(meta=graph)
    g.add_node(name, kind="EP", value=node)
    g.add_node(("DP", 1), kind="DP")
    g.add_edge(("DP", 1), name, key="unfolds_to", value=edge)
    for suffix in (".json", ".graphml"):
        path = tmp_path_factory.mktemp("g") / f"g{suffix}"
        pf.write_graph(g, path)
        assert same_graph(g, pf.read_graph(path)), suffix


def test_bad_graph_paths_are_named(tmp_path):
    with pytest.raises(pf.InvalidInputError, match=".json or .graphml"):
        pf.write_graph(nx.Graph(), tmp_path / "g.txt")
    with pytest.raises(pf.InvalidInputError, match="no graph file"):
        pf.read_graph(tmp_path / "missing.json")
    with pytest.raises(pf.InvalidInputError, match="type object"):
        pf.write_graph(nx.Graph(x=object()), tmp_path / "g.json")


def test_a_bad_track_parameter_is_refused_before_any_work():
    with pytest.raises(pf.InvalidInputError, match="track must name"):
        pf.singularity_graph(string.family(), ("Omega", "k"), {"d": 0.1}, {"Omega": (0.3, 0.4)}, track=("k", 0.0))


def test_a_given_search_needs_no_window():
    # mypy found it: with search= and no window, the default cut window read window[plane[0]] (TypeError on None)
    fam, plane, fixed = rotor6.family(), ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02}
    window = {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)}
    search = pf.find_eps(fam, plane, fixed, window)
    g = pf.singularity_graph(fam, plane, fixed, search=search)
    h = pf.singularity_graph(fam, plane, fixed, window, search=search)
    assert sorted(g.edges(keys=True)) == sorted(h.edges(keys=True))
    assert ("EP0", "EP1", "segment_Im") in g.edges(keys=True)
    for u, v, k, a in g.edges(keys=True, data=True):
        assert same(a, h.edges[u, v, k])
