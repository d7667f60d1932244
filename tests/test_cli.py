"""The pathfollow command."""

import subprocess
import sys

import pytest

from pathfollow.cli import main
from problems.bratu import FOLD_1D


def test_help_runs():
    out = subprocess.run([sys.executable, "-m", "pathfollow.cli", "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "demo" in out.stdout


def test_demo_prints_the_fold(capsys, tmp_path):
    assert main(["demo", "--n", "100", "--quiet", "--save", str(tmp_path / "b.json")]) == 0
    out = capsys.readouterr().out
    assert "fold" in out and "status: stopped" in out
    fold_line = next(line for line in out.splitlines() if line.startswith("fold "))
    assert abs(float(fold_line.split()[1]) - FOLD_1D) < 2e-4
    assert (tmp_path / "b.json").exists()


def test_bad_arguments_exit_2():
    with pytest.raises(SystemExit) as info:
        main(["demo", "--n", "0"])
    assert info.value.code == 2


@pytest.mark.parametrize("command", ["reproduce", "campbell", "eps", "graph", "demo"])
def test_every_command_has_help(command):
    out = subprocess.run([sys.executable, "-m", "pathfollow.cli", command, "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "usage" in out.stdout


@pytest.mark.parametrize("argv, message", [
    (["campbell", "rotor7", "--out", "x.png"], "unknown model 'rotor7'"),
    (["eps", "shaft", "--set", "foo=1"], "unknown parameter 'foo'"),
    (["eps", "shaft", "--set", "kappa=1"], "spans the plane"),
    (["graph", "string", "--set", "d=abc", "-o", "g.json"], "needs a number"),
    (["campbell", "shaft", "--span", "0:x", "--out", "x.png"], "A:B"),
    (["graph", "shaft", "-o", "g.txt"], ".graphml or .json"),
])
def test_bad_model_or_parameter_exits_2_with_a_clear_message(capsys, argv, message):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_campbell_csv_is_the_diagram_exactly(tmp_path, capsys):
    import numpy as np

    import pathfollow as pf
    from problems import shaft

    path = tmp_path / "cd.csv"
    assert main(["campbell", "shaft", "--set", "kappa=0.1", "--span", "0:3", "--points", "31", "--out", str(path), "--quiet"]) == 0
    cd = pf.CampbellDiagram.load(path)
    direct = pf.campbell(shaft.family(), "Omega", (0, 3), {"kappa": 0.1}, p_eval=np.linspace(0, 3, 31))
    assert [np.array_equal(a.eigenvalue, b.eigenvalue) for a, b in zip(cd.branches, direct.branches)] == [True] * 4
    assert "divergence" in capsys.readouterr().out  # the shaft diverges near the critical speed Omega = 2
    assert main(["campbell", "shaft", "--span", "0:3", "--out", str(tmp_path / "cd.png"), "--quiet"]) == 0
    assert (tmp_path / "cd.png").stat().st_size > 10_000


def test_eps_json_has_the_shafts_exact_eps(capsys):
    import json

    assert main(["eps", "shaft", "--set", "mu1=0", "--set", "mu2=0", "--json", "--quiet"]) == 0
    data = json.loads(capsys.readouterr().out)
    at_rest = sorted(round(ep["params"]["kappa"], 12) for ep in data["eps"] if abs(ep["params"]["Omega"]) < 1e-12)
    assert at_rest == [-0.4, 0.4]  # (cf3): kappa = +-2 beta from the doublet 2i (the window holds Im lambda >= 0)
    assert all(ep["residual"] <= 1e-10 and ep["parent"] is not None for ep in data["eps"])


def test_graph_command_writes_a_readable_singularity_graph(tmp_path):
    import pathfollow as pf

    path = tmp_path / "g.graphml"
    assert main(["graph", "string", "--window", "0.3:0.4", "--frequency", "1:2", "-o", str(path), "--quiet"]) == 0
    g = pf.read_graph(path)
    kinds = sorted(a["kind"] for _, a in g.nodes(data=True))
    assert kinds == ["DP", "EP", "EP"] and g.nodes["DP0"]["m"] == 2


def test_reproduce_writes_every_figure_graphs_and_a_table(tmp_path, capsys):
    import pathfollow as pf

    assert main(["reproduce", "--out", str(tmp_path), "--dpi", "40", "--quiet"]) == 0
    names = {p.name for p in tmp_path.iterdir()}
    for k in range(1, 8):
        assert any(n.startswith(f"fig{k}") and n.endswith(".png") for n in names), k
    for model in ("rotor6", "shaft", "string"):
        assert {f"{model}_graph.graphml", f"{model}_graph.json"} <= names
        g = pf.read_graph(tmp_path / f"{model}_graph.json")
        assert all(a["kind"] in ("DP", "EP") for _, a in g.nodes(data=True))
    table = capsys.readouterr().out
    assert "string  EP0" in table and "rotor6  DP0" in table
