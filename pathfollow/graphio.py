"""Exact GraphML and JSON round trips of networkx graphs whose attributes hold complex numbers and arrays.

Attributes that GraphML and JSON cannot hold natively (complex numbers, numpy arrays, tuples,
dicts with non-string keys, numpy scalars) are encoded as tagged JSON objects — in GraphML as
strings with the prefix ``pf-json:`` — and decoded on reading: every node, edge, key and
attribute comes back equal, arrays with their dtype and shape. Floats are written with
``repr`` and so are exact.
"""

from __future__ import annotations

import json
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import networkx as nx
import numpy as np

from .errors import InvalidInputError, read_checked

__all__ = ["write_graph", "read_graph"]

_TAG = "__pf__"
_PREFIX = "pf-json:"
_FORMAT = "pathfollow-graph"
_CLASSES = {
    (False, False): nx.Graph,
    (True, False): nx.DiGraph,
    (False, True): nx.MultiGraph,
    (True, True): nx.MultiDiGraph,
}
"""The networkx class for ``(directed, multigraph)``."""


def _attribute_to_json(v: Any) -> Any:
    """A JSON-ready value that :func:`_attribute_from_json` turns back into ``v`` (arrays inline, tagged: the graph
    files' own format, not :meth:`Result.save`'s tree with the arrays beside it)."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, np.bool_):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v)
    if isinstance(v, (complex, np.complexfloating)):
        return {_TAG: "complex", "re": float(v.real), "im": float(v.imag)}
    if isinstance(v, np.ndarray):
        if v.dtype.kind not in "biufc":
            raise InvalidInputError(f"cannot write an array of dtype {v.dtype}: use numbers")
        out = {_TAG: "ndarray", "dtype": v.dtype.str, "shape": list(v.shape), "re": v.real.ravel().tolist()}
        if v.dtype.kind == "c":
            out["im"] = v.imag.ravel().tolist()
        return out
    if isinstance(v, tuple):
        return {_TAG: "tuple", "items": [_attribute_to_json(x) for x in v]}
    if isinstance(v, list):
        return [_attribute_to_json(x) for x in v]
    if isinstance(v, dict):
        if all(isinstance(k, str) for k in v) and _TAG not in v:
            return {k: _attribute_to_json(x) for k, x in v.items()}
        return {_TAG: "dict", "items": [[_attribute_to_json(k), _attribute_to_json(x)] for k, x in v.items()]}
    raise InvalidInputError(
        f"cannot write an attribute of type {type(v).__name__}: use numbers, strings, arrays, lists or dicts"
    )


def _attribute_from_json(v: Any) -> Any:
    """The attribute value written by :func:`_attribute_to_json`."""
    if isinstance(v, list):
        return [_attribute_from_json(x) for x in v]
    if not isinstance(v, dict):
        return v
    tag = v.get(_TAG)
    if tag is None:
        return {k: _attribute_from_json(x) for k, x in v.items()}
    if tag == "complex":
        return complex(v["re"], v["im"])
    if tag == "ndarray":
        dtype = np.dtype(v["dtype"])
        if dtype.kind != "c":
            return np.array(v["re"], dtype=dtype).reshape(v["shape"])
        data = np.empty(len(v["re"]), dtype=dtype)
        data.real, data.imag = v["re"], v["im"]  # (re + 1j * im would turn an infinite im into nan + inf j)
        return data.reshape(v["shape"])
    if tag == "tuple":
        return tuple(_attribute_from_json(x) for x in v["items"])
    if tag == "dict":
        return {_attribute_from_json(k): _attribute_from_json(x) for k, x in v["items"]}
    raise InvalidInputError(f"unknown encoded value {tag!r} in the graph file")


_XML_UNSAFE = re.compile("[\x00-\x08\x0b-\x1f\ud800-\udfff\ufffe\uffff]")  # lost or refused by XML text (\r included)
_ID_UNSAFE = re.compile("[\t\n]")  # ids are XML attributes: whitespace there is normalised


def _plain(v: str) -> bool:
    return bool(v) and not v.startswith(_PREFIX) and not _XML_UNSAFE.search(v)


def _id(n: Any) -> str:
    return (
        n
        if isinstance(n, str) and _plain(n) and not _ID_UNSAFE.search(n)
        else _PREFIX + json.dumps(_attribute_to_json(n))
    )


def _to_graphml(v: Any) -> Any:
    """Native GraphML types stay; anything else (and strings XML would not keep) becomes a tagged string."""
    if isinstance(v, (bool, int, float)) and not isinstance(v, np.generic) or (isinstance(v, str) and _plain(v)):
        return v
    if isinstance(v, np.generic) and v.dtype.kind in "biuf":
        return v.item()
    return _PREFIX + json.dumps(_attribute_to_json(v))


def _from_graphml(v: Any) -> Any:
    return _attribute_from_json(json.loads(v[len(_PREFIX) :])) if isinstance(v, str) and v.startswith(_PREFIX) else v


def _suffix(path) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in (".json", ".graphml"):
        raise InvalidInputError(f"graph files end in .json or .graphml, got {str(path)!r}")
    return suffix


def write_graph(g: nx.Graph, path) -> None:
    """Write ``g`` (any networkx graph) to ``path``: GraphML (``.graphml``) or JSON (``.json``).

    Examples
    --------
    >>> import tempfile
    >>> import pathfollow as pf
    >>> from problems import rotor6
    >>> g = pf.singularity_graph(rotor6.family(), ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02},
    ...                          {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)}, labels=rotor6.indices)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     pf.write_graph(g, f"{folder}/rotor.graphml")
    ...     back = pf.read_graph(f"{folder}/rotor.graphml")
    >>> sorted(back.nodes) == sorted(g.nodes), back.nodes["DP0"]["eigenvalue"] == g.nodes["DP0"]["eigenvalue"]
    (True, True)
    """
    if _suffix(path) == ".json":
        data = {
            "format": _FORMAT,
            "version": 1,
            "directed": g.is_directed(),
            "multigraph": g.is_multigraph(),
            "graph": _attribute_to_json(dict(g.graph)),
            "nodes": [[_attribute_to_json(n), _attribute_to_json(dict(a))] for n, a in g.nodes(data=True)],
            "edges": [
                [_attribute_to_json(u), _attribute_to_json(v), _attribute_to_json(k), _attribute_to_json(dict(a))]
                for u, v, k, a in g.edges(keys=True, data=True)
            ]
            if g.is_multigraph()
            else [
                [_attribute_to_json(u), _attribute_to_json(v), None, _attribute_to_json(dict(a))]
                for u, v, a in g.edges(data=True)
            ],
        }
        Path(path).write_text(json.dumps(data, indent=1))
        return
    h = nx.MultiDiGraph() if g.is_directed() else nx.MultiGraph()
    h.graph.update({k: _to_graphml(v) for k, v in g.graph.items()})
    h.graph["pf_multigraph"] = g.is_multigraph()
    for n, a in g.nodes(data=True):
        h.add_node(_id(n), **{k: _to_graphml(v) for k, v in a.items()})
    edges = g.edges(keys=True, data=True) if g.is_multigraph() else ((u, v, None, a) for u, v, a in g.edges(data=True))
    for i, (u, v, k, a) in enumerate(edges):
        h.add_edge(
            _id(u),
            _id(v),
            key=f"e{i}" if k is None else _PREFIX + json.dumps(_attribute_to_json(k)),
            **{key: _to_graphml(x) for key, x in a.items()},
        )
    nx.write_graphml(h, path)


def read_graph(path) -> nx.Graph:
    """Read a graph written by :func:`write_graph` (suffix ``.graphml`` or ``.json``).

    Raises
    ------
    InvalidInputError
        When the file is missing, truncated, not written by :func:`write_graph`, or malformed;
        the message names the file and what is wrong.

    Examples
    --------
    >>> import tempfile
    >>> import networkx as nx
    >>> import pathfollow as pf
    >>> g = nx.MultiDiGraph()
    >>> g.add_node("EP0", kind="EP", params={"Omega": 0.66, "kappa": 0.016}, eigenvalue=0.0095 + 1.67j)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     pf.write_graph(g, f"{folder}/g.json")
    ...     back = pf.read_graph(f"{folder}/g.json")
    >>> back.nodes["EP0"]
    {'kind': 'EP', 'params': {'Omega': 0.66, 'kappa': 0.016}, 'eigenvalue': (0.0095+1.67j)}
    >>> pf.read_graph(f"{folder}/g.json")            # the folder is gone
    Traceback (most recent call last):
        ...
    pathfollow.errors.InvalidInputError: no graph file '.../g.json'
    """
    suffix = _suffix(path)
    if not Path(path).is_file():
        raise InvalidInputError(f"no graph file {str(path)!r}")
    read = _read_json if suffix == ".json" else _read_graphml
    return read_checked(read, path, "graph", "pathfollow.write_graph", (ET.ParseError, nx.NetworkXError))


def _read_json(path) -> nx.Graph:
    data = json.loads(Path(path).read_text())
    if not isinstance(data, dict) or data.get("format") != _FORMAT:
        raise InvalidInputError(f'no "format": {_FORMAT!r} field (not written by write_graph)')
    for key, kind in (("directed", bool), ("multigraph", bool), ("graph", dict), ("nodes", list), ("edges", list)):
        if not isinstance(data.get(key), kind):
            raise InvalidInputError(f"field {key!r} is missing or not a {kind.__name__}")
    if not all(isinstance(e, list) and len(e) == 2 and isinstance(e[1], dict) for e in data["nodes"]):
        raise InvalidInputError("every node must be a pair [node, attributes]")
    if not all(isinstance(e, list) and len(e) == 4 and isinstance(e[3], dict) for e in data["edges"]):
        raise InvalidInputError("every edge must be [u, v, key, attributes]")
    g = _CLASSES[data["directed"], data["multigraph"]]()
    g.graph.update(_attribute_from_json(data["graph"]))
    for n, a in data["nodes"]:
        g.add_node(_attribute_from_json(n), **_attribute_from_json(a))
    for u, v, k, a in data["edges"]:
        if g.is_multigraph():
            g.add_edge(
                _attribute_from_json(u), _attribute_from_json(v), key=_attribute_from_json(k), **_attribute_from_json(a)
            )
        else:
            g.add_edge(_attribute_from_json(u), _attribute_from_json(v), **_attribute_from_json(a))
    return g


def _read_graphml(path) -> nx.Graph:
    h = nx.read_graphml(path, force_multigraph=True)
    if "pf_multigraph" not in h.graph:
        raise InvalidInputError("it has no pf_multigraph attribute, so it was not written by write_graph")
    multigraph = h.graph.pop("pf_multigraph")
    if not isinstance(multigraph, bool):
        raise InvalidInputError(f"its pf_multigraph attribute is {multigraph!r}, not true or false")
    for key in ("node_default", "edge_default"):  # added by networkx's reader
        if h.graph.get(key) == {}:
            del h.graph[key]
    directed = h.is_directed()
    g = _CLASSES[directed, multigraph]()
    g.graph.update({k: _from_graphml(v) for k, v in h.graph.items()})
    for n, a in h.nodes(data=True):
        g.add_node(_from_graphml(n), **{k: _from_graphml(v) for k, v in a.items()})
    for u, v, k, a in h.edges(keys=True, data=True):
        attrs = {key: _from_graphml(x) for key, x in a.items()}
        if multigraph:
            g.add_edge(_from_graphml(u), _from_graphml(v), key=_from_graphml(k), **attrs)
        else:
            g.add_edge(_from_graphml(u), _from_graphml(v), **attrs)
    return g
