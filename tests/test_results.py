"""Every result type shares ``status``, ``message``, ``success`` and exact save/load (pathfollow.results).

Each result is computed on a paper model, saved, loaded, and compared field by field with the
original: arrays bit for bit (NaN where NaN), numbers exactly, nested records recursively.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

import pathfollow as pf
from pathfollow.results import Result
from problems import rotor6, shaft


def same(a, b) -> bool:
    """Exact equality of two saved values (records compared field by field; links left out)."""
    if dataclasses.is_dataclass(a):
        skip = getattr(a, "_unsaved", ())
        return type(a) is type(b) and all(
            same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a) if f.name not in skip
        )
    if isinstance(a, np.ndarray):
        return (
            isinstance(b, np.ndarray)
            and a.dtype == b.dtype
            and a.shape == b.shape
            and (
                all(same(x, y) for x, y in zip(a.ravel(), b.ravel()))
                if a.dtype == object
                else np.array_equal(a, b, equal_nan=a.dtype.kind in "fc")
            )
        )
    if isinstance(a, (list, tuple)):
        return type(a) is type(b) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, dict):
        return isinstance(b, dict) and a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)
    if isinstance(a, (float, complex, np.number)) and not isinstance(a, (bool, np.bool_)):  # (numpy scalars load
        return isinstance(b, (float, complex, np.number)) and (
            a == b or bool(np.isnan(a) and np.isnan(b))
        )  # as floats)
    return type(a) is type(b) and a == b


@pytest.fixture(scope="module")
def results():
    fam = shaft.family()
    ep = pf.locate_ep(fam, {"Omega": 0.0, "kappa": 0.4, "lambda": 2.05j}, ("Omega", "kappa"), {"beta": 0.2})
    curve = pf.track_ep(fam, ep, "beta", (0.2, 0.1))
    cd = pf.campbell(rotor6.family(), "Omega", (0.0, 8.0), fixed=rotor6.FIG1, p_eval=np.linspace(0, 8, 101))
    branch = next(b for b in cd.branches if b.exceptional_points)
    rfam = rotor6.family()
    eps = pf.find_eps(
        rfam, ("Omega", "kappa"), {"delta": 0.01, "nu": 0.02}, {"Omega": (0.6, 0.7), "frequency": (1.0, 2.0)}
    )
    cut = pf.branch_cuts(rfam, eps[0], window={"Omega": (0.6, 0.75), "kappa": (-0.05, 0.05)}, others=eps)[0]
    fold = pf.continuation(lambda x, p: np.array([x[0] ** 2 - p]), np.array([1.0]), 1.0, (1.0, -1.0), progress=False)
    return {
        "ExceptionalPoint": ep,
        "EPCurve": curve,
        "EigenBranch": branch,
        "BranchEP": branch.exceptional_points[0],
        "BranchCut": cut,
        "Branch": fold,
        "EP found by find_eps": eps[0],
    }


@pytest.mark.parametrize(
    "name", ["ExceptionalPoint", "EPCurve", "EigenBranch", "BranchEP", "BranchCut", "Branch", "EP found by find_eps"]
)
def test_save_and_load_are_exact(results, name, tmp_path):
    result = results[name]
    assert isinstance(result, Result) and isinstance(result.status, str) and isinstance(result.message, str)
    assert result.success
    path = tmp_path / "result.npz"
    result.save(path)
    back = type(result).load(path)
    assert same(result, back)
    assert back.success == result.success


def test_load_refuses_another_type_and_other_files(results, tmp_path):
    results["ExceptionalPoint"].save(tmp_path / "ep.npz")
    with pytest.raises(pf.InvalidInputError, match="holds a ExceptionalPoint, not a EPCurve"):
        pf.EPCurve.load(tmp_path / "ep.npz")
    np.savez(tmp_path / "other.npz", x=np.ones(3))
    with pytest.raises(pf.InvalidInputError, match="not a saved pathfollow result"):
        pf.ExceptionalPoint.load(tmp_path / "other.npz")
    with pytest.raises(pf.InvalidInputError, match=".npz"):
        results["ExceptionalPoint"].save(tmp_path / "ep.json")
