"""Malformed input to the public API is one clear pathfollow error, never a raw TypeError/IndexError/KeyError.

Hypothesis generates the malformed inputs (complex, text, None, NaN/inf, ragged or empty arrays,
truncated, foreign or hand-edited files); the reference is the exception hierarchy itself: every
error must be a :class:`pathfollow.PathfollowError` whose message names what is wrong.
"""

from __future__ import annotations

import json
import math
import tempfile
from pathlib import Path

import networkx as nx
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pathfollow as pf

FAST = settings(max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
F = lambda x, p: x**2 - p

not_finite = st.sampled_from([math.nan, math.inf, -math.inf])
complex_numbers = st.complex_numbers(allow_nan=False, allow_infinity=False).filter(lambda z: z.imag != 0)
non_numbers = st.one_of(
    st.text(max_size=5), st.none(), st.dictionaries(st.text(max_size=3), st.integers(), max_size=2), st.just(object())
)
bad_scalars = st.one_of(complex_numbers, non_numbers, not_finite)


# ------------------------------------------------------------------ pf.continuation
bad_x0 = st.one_of(
    st.lists(complex_numbers, min_size=1, max_size=3),
    st.lists(st.one_of(st.text(min_size=1, max_size=3), st.none()), min_size=1, max_size=3),
    st.lists(not_finite, min_size=1, max_size=3),
    st.just([]),
    st.just([[1.0], [1.0, 2.0]]),
    st.just([[1.0, 2.0]]),
    st.text(max_size=4),
    st.dictionaries(st.text(max_size=3), st.floats(), max_size=2),
)


@FAST
@given(bad_x0)
def test_continuation_names_a_malformed_x0(x0):
    with pytest.raises(pf.PathfollowError):
        pf.continuation(F, x0, 1.0, (0.0, 2.0))


@FAST
@given(bad_scalars)
def test_continuation_names_a_malformed_p0(p0):
    with pytest.raises(pf.PathfollowError, match="p0"):
        pf.continuation(F, [1.0], p0, (0.0, 2.0))


@FAST
@given(st.one_of(bad_scalars.map(lambda v: (0.0, v)), st.tuples(st.floats(0, 1)), st.text(max_size=3), st.none()))
def test_continuation_names_a_malformed_p_span(span):
    with pytest.raises(pf.PathfollowError, match="p_span"):
        pf.continuation(F, [1.0], 1.0, span)


@FAST
@given(st.one_of(not_finite, complex_numbers, st.none(), st.text(max_size=3), st.just([1.0, 2.0])))
def test_an_event_that_is_not_one_finite_real_number_is_named(value):
    event = pf.Event(lambda x, p, value=value: value, name="odd")
    with pytest.raises(pf.PathfollowError, match="'odd'"):
        pf.continuation(F, [1.0], 1.0, (0.0, 2.0), events=[event])


# ------------------------------------------------------------------ pf.QuadraticFamily and resolve
GOOD = np.eye(2)
bad_matrices = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf]).map(lambda v: np.array([[1.0, v], [0.0, 1.0]])),
    st.text(max_size=4),
    st.none(),
    st.just([[1.0], [1.0, 2.0]]),
    st.just(np.zeros((2, 3))),
    st.just(np.zeros((0, 0))),
    st.just(np.eye(3)),  # mismatched with the other two
    st.just(np.zeros((2, 2, 2))),
    st.just(lambda Omega="fast": np.eye(2)),
    st.just(lambda Omega=math.nan: np.eye(2)),
    st.just(lambda Omega=1j: np.eye(2)),
    st.just(lambda Omega: "not a matrix"),
    st.just(lambda Omega: np.full((2, 2), math.nan)),
    st.just(lambda *args: np.eye(2)),
)


@FAST
@given(bad_matrices, st.integers(0, 2))
def test_quadratic_family_names_a_malformed_coefficient(bad, where):
    mats = [GOOD, GOOD, GOOD]
    mats[where] = bad
    with pytest.raises(pf.PathfollowError):
        pf.QuadraticFamily(*mats)


FAMILY = pf.QuadraticFamily(
    np.eye(2),
    lambda Omega: Omega * np.array([[0.0, 2.0], [-2.0, 0.0]]),
    lambda kappa=0.0: np.diag([1.0, 4.0]) + kappa * np.eye(2),
)


@FAST
@given(st.sampled_from(["Omega", "kappa"]), st.one_of(bad_scalars, st.just([1.0, 2.0]), st.just(np.array([1.0, 2.0]))))
def test_resolve_names_a_malformed_parameter_value(name, value):
    with pytest.raises(pf.PathfollowError, match=repr(name)):
        FAMILY.resolve({name: value})


@FAST
@given(
    st.one_of(
        st.lists(st.integers(), min_size=1, max_size=3),
        st.text(min_size=1, max_size=3),
        st.integers(),
        st.dictionaries(
            st.text(min_size=1, max_size=4).filter(lambda k: k not in FAMILY.params),
            st.floats(),
            min_size=1,
            max_size=2,
        ),
    )
)
def test_resolve_names_a_malformed_mapping(values):
    with pytest.raises(pf.PathfollowError):
        FAMILY.resolve(values)


def test_campbell_names_a_malformed_fixed_value():
    with pytest.raises(pf.InvalidInputError, match="'kappa'.*complex"):
        pf.campbell(FAMILY, "Omega", (0.0, 1.0), {"kappa": 0.1j})


# ------------------------------------------------------------------ files: pf.load_branch, pf.read_graph
def _branch() -> pf.Branch:
    return pf.continuation(lambda x, p: x * (p - x**2), [0.0], -1.0, (-1.0, 1.0), ds=0.1)


BRANCH = _branch()


def _graph() -> nx.MultiDiGraph:
    g = nx.MultiDiGraph(plane=["Omega", "kappa"])
    g.add_node("DP0", kind="DP", eigenvalue=2j, params={"Omega": 0.0})
    g.add_node("EP0", kind="EP", eigenvalue=0.1 + 2j, status="converged")
    g.add_edge("DP0", "EP0", key="unfolds_to", kind="unfolds_to", params={"Omega": np.linspace(0, 1, 3)})
    return g


def _written(kind: str, suffix: str) -> bytes:
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"x{suffix}"
        BRANCH.save(path) if kind == "branch" else pf.write_graph(_graph(), path)
        return path.read_bytes()


WRITTEN = {
    (k, s): _written(k, s)
    for k, s in [("branch", ".json"), ("branch", ".npz"), ("graph", ".json"), ("graph", ".graphml")]
}
READ = {"branch": pf.load_branch, "graph": pf.read_graph}


def _read(kind: str, suffix: str, data: bytes):
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / f"x{suffix}"
        path.write_bytes(data)
        return READ[kind](path)


FILES = st.sampled_from(sorted(WRITTEN))


def test_the_files_read_back():
    assert _read("branch", ".json", WRITTEN["branch", ".json"]) == BRANCH
    assert _read("branch", ".npz", WRITTEN["branch", ".npz"]) == BRANCH
    assert set(_read("graph", ".graphml", WRITTEN["graph", ".graphml"]).nodes) == {"DP0", "EP0"}


@FAST
@given(FILES, st.data())
def test_a_truncated_file_is_named(file, data):
    content = WRITTEN[file]
    cut = data.draw(st.integers(0, len(content.rstrip()) - 1))  # (a lost final newline loses nothing)
    with pytest.raises(pf.PathfollowError, match="x\\."):
        _read(*file, content[:cut])


@FAST
@given(FILES, st.binary(max_size=200))
def test_a_file_of_other_content_is_named(file, content):
    with pytest.raises(pf.PathfollowError):
        _read(*file, content)


wrong_json_values = st.one_of(
    st.none(),
    st.integers(),
    st.text(max_size=3),
    st.lists(st.integers(), max_size=2),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)
BRANCH_KEYS = ["status", "message", "stats", "special_points", "arrays"]
GRAPH_KEYS = ["format", "directed", "multigraph", "graph", "nodes", "edges"]


@FAST
@given(st.sampled_from(BRANCH_KEYS), st.booleans(), wrong_json_values)
def test_a_branch_json_with_a_missing_or_wrong_field_is_named(key, delete, value):
    meta = json.loads(WRITTEN["branch", ".json"])
    if delete:
        del meta[key]
    else:
        if type(value) is type(meta[key]):
            value = None
        meta[key] = value
    with pytest.raises(pf.PathfollowError, match="not a readable pathfollow branch"):
        _read("branch", ".json", json.dumps(meta).encode())


@FAST
@given(
    st.sampled_from(["p", "x", "tangent", "residual"]),
    st.sampled_from(["shape", "dtype", "values", None]),
    wrong_json_values,
)
def test_a_branch_json_with_a_malformed_array_is_named(array, key, value):
    meta = json.loads(WRITTEN["branch", ".json"])
    if key is None:
        del meta["arrays"][array]
    else:
        meta["arrays"][array][key] = value
    with pytest.raises(pf.PathfollowError, match="not a readable pathfollow branch"):
        _read("branch", ".json", json.dumps(meta).encode())


@FAST
@given(st.sampled_from(GRAPH_KEYS), st.booleans(), wrong_json_values)
def test_a_graph_json_with_a_missing_or_wrong_field_is_named(key, delete, value):
    data = json.loads(WRITTEN["graph", ".json"])
    if delete:
        del data[key]
    else:
        if type(value) is type(data[key]) or (key == "format" and value == "pathfollow-graph"):
            value = None
        data[key] = value
    with pytest.raises(pf.PathfollowError, match="not a readable pathfollow graph"):
        _read("graph", ".json", json.dumps(data).encode())


@FAST
@given(st.sampled_from(["nodes", "edges"]), wrong_json_values)
def test_a_graph_json_with_malformed_entries_is_named(key, value):
    data = json.loads(WRITTEN["graph", ".json"])
    data[key] = [value]
    with pytest.raises(pf.PathfollowError, match="not a readable pathfollow graph"):
        _read("graph", ".json", json.dumps(data).encode())


def test_a_graphml_file_not_written_by_pathfollow_is_named(tmp_path):
    nx.write_graphml(nx.path_graph(3), tmp_path / "other.graphml")
    with pytest.raises(pf.InvalidInputError, match="not written by write_graph"):
        pf.read_graph(tmp_path / "other.graphml")


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(pf.InvalidInputError, match="no branch file"):
        pf.load_branch(tmp_path / "none.npz")
    with pytest.raises(pf.InvalidInputError, match="no graph file"):
        pf.read_graph(tmp_path / "none.json")


def test_switch_branch_index_out_of_range():
    with pytest.raises(pf.InvalidInputError, match="out of range"):
        pf.switch_branch(BRANCH, 99)


# ------------------------------------------------------------------ pf.campbell: p_eval, options, methods
def _shaft():
    from problems import shaft

    return shaft.family()


p_evals = st.one_of(
    st.just([]),
    st.just([0.0, 0.5, 0.5, 1.0]),  # a repeat
    st.just([0.0, 1.0, 0.5]),  # goes back
    st.just([0.0, 1.5]),  # outside the span (0, 1)
    st.just([[0.0, 1.0]]),
    st.lists(not_finite, min_size=1, max_size=3),
    st.lists(st.text(min_size=1, max_size=2), min_size=1, max_size=2),
)


@FAST
@given(p_evals, st.sampled_from(["auto", "arclength", "track", "eig"]))
def test_campbell_names_a_malformed_p_eval_on_every_method(p_eval, method):
    with pytest.raises(pf.InvalidInputError, match="p_eval"):
        pf.campbell(_shaft(), "Omega", (0.0, 1.0), p_eval=p_eval, method=method)


@pytest.mark.parametrize(
    "method, options, match",
    [
        ("eig", {"bogus": 1}, "takes no option"),
        ("eig", {"max_steps": 10}, "takes no option"),
        ("arclength", {"max_halvings": 3}, "takes no option"),
        ("track", {"max_segments": 3}, "takes no option"),
        ("eig", {"k": 2}, "window="),
        ("nope", {}, "method must be"),
    ],
)
def test_campbell_refuses_options_its_method_does_not_take(method, options, match):
    with pytest.raises(pf.InvalidInputError, match=match):
        pf.campbell(_shaft(), "Omega", (0.0, 1.0), p_eval=[0.0, 1.0], method=method, **options)


def test_eig_honours_the_window_and_refuses_a_singular_leading_matrix():
    cd = pf.campbell(_shaft(), "Omega", (0.0, 1.0), p_eval=[0.0, 0.5, 1.0], method="eig", window=(0.0, 10.0))
    assert len(cd.branches) == 2 and all(b.eigenvalue[0].imag >= 0 for b in cd.branches)
    singular = pf.QuadraticFamily(np.diag([1.0, 0.0]), np.eye(2), lambda Omega: np.eye(2) * (1 + Omega))
    with pytest.raises(pf.InvalidInputError, match="leading coefficient"):
        pf.campbell(singular, "Omega", (0.0, 1.0), p_eval=[0.0, 1.0], method="eig")
