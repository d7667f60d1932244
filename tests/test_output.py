"""Output a user can load and read: the Campbell CSV in pandas and numpy, short summaries, named kinds.

References: the shaft's Campbell diagram itself (its exact eigenvalues, read back by two
independent CSV readers, compared to within rounding of the decimal text), and the closed-form
pitchfork ``x (p - x^2)`` for the branch summaries.
"""

from __future__ import annotations

import numpy as np
import pytest

import pathfollow as pf
from problems import shaft


@pytest.fixture(scope="module")
def diagram():
    return pf.campbell(shaft.family(), "Omega", (0.0, 3.0), {"kappa": 0.1}, p_eval=np.linspace(0, 3, 11))


@pytest.fixture(scope="module")
def csv_file(diagram, tmp_path_factory):
    path = tmp_path_factory.mktemp("csv") / "cd.csv"
    diagram.save(path)
    return path


def _columns(diagram):
    records = diagram.to_records()
    return {key: np.array([r[key] for r in records]) for key in ("branch", "Omega", "re", "im", "krein")}


def test_the_csv_opens_in_pandas_with_comment_only(diagram, csv_file):
    pd = pytest.importorskip("pandas")
    with open(csv_file) as f:
        frame = pd.read_csv(f, comment="#")
    assert list(frame.columns) == ["branch", "Omega", "re", "im", "krein"]
    expected = _columns(diagram)
    assert len(frame) == len(expected["re"]) == 4 * 11
    for key, values in expected.items():
        assert np.allclose(frame[key].to_numpy(dtype=float), values, rtol=1e-14, atol=1e-300), key


def test_the_csv_opens_in_numpy_genfromtxt_with_names(diagram, csv_file):
    # genfromtxt's own default delimiter is whitespace, pandas' is the comma: a comma-separated file
    # needs delimiter="," in genfromtxt (as any CSV does); the header comes first so names=True finds it
    with open(csv_file) as f:
        table = np.genfromtxt(f, names=True, delimiter=",")
    assert table.dtype.names == ("branch", "Omega", "re", "im", "krein")
    expected = _columns(diagram)
    assert table.shape == (4 * 11,)
    for key, values in expected.items():
        assert np.allclose(table[key], values, rtol=1e-14, atol=1e-300), key


def test_the_csv_reads_back_exactly(diagram, csv_file):
    back = pf.CampbellDiagram.load(csv_file)
    assert back.param == "Omega" and back.span == diagram.span and back.fixed == diagram.fixed
    for a, b in zip(diagram.branches, back.branches):
        assert np.array_equal(a.p, b.p) and np.array_equal(a.eigenvalue, b.eigenvalue)
        assert list(a.krein) == list(b.krein) and (a.status, a.label) == (b.status, b.label)


def test_a_csv_in_the_earlier_layout_still_loads(diagram, tmp_path, csv_file):
    lines = csv_file.read_text().splitlines()
    meta = lines[1][len("# pathfollow-campbell ") :]
    (tmp_path / "old.csv").write_text("\n".join([f"# {meta}", lines[0], *lines[2:]]) + "\n")
    back = pf.CampbellDiagram.load(tmp_path / "old.csv")
    assert all(np.array_equal(a.eigenvalue, b.eigenvalue) for a, b in zip(diagram.branches, back.branches))


def test_an_eigen_branch_prints_as_a_summary(diagram):
    text = str(diagram.branches[0])
    assert text.startswith("EigenBranch(") and "completed" in text and "11 points" in text and "p in [0, 3]" in text
    assert len(text) < 300 and "array" not in text


def test_a_branch_prints_as_a_summary():
    br = pf.continuation(lambda x, p: x * (p - x**2), [0.0], -1.0, (-1.0, 1.0), ds=0.05)
    text = repr(br)
    assert "status='completed'" in text and f"{len(br)} points" in text and "p in [-1, 1]" in text
    assert "branch_point: 1" in text and len(text) < 200 and "array" not in text
    assert str(br) == text


def test_an_unknown_kind_lists_the_kinds_present_and_known():
    event = pf.Event(lambda x, p: x[0] - 0.5, name="half")
    br = pf.continuation(lambda x, p: x**2 - p, [0.1], 0.01, (0.0, 1.0), ds=0.05, events=[event])
    assert len(br.points("half")) == 1 and br.points("branch_point") == [] and br.points("fold") == []
    with pytest.raises(
        pf.InvalidInputError, match=r"'folds'.*present: \['half'\].*'fold', 'branch_point', 'hopf', 'half'"
    ):
        br.points("folds")


def test_a_loaded_branch_knows_its_kinds(tmp_path):
    br = pf.continuation(lambda x, p: x * (p - x**2), [0.0], -1.0, (-1.0, 1.0), ds=0.05)
    br.save(tmp_path / "b.npz")
    back = pf.load_branch(tmp_path / "b.npz")
    assert len(back.points("branch_point")) == 1
    with pytest.raises(pf.InvalidInputError, match="branch_point"):
        back.points("bp")
