"""The pathfollow command."""

import subprocess
import sys

import pytest
from references import companion_eigenvalues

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


@pytest.mark.parametrize("command", ["reproduce", "campbell", "rotor", "boundary", "eps", "graph", "demo"])
def test_every_command_has_help(command):
    out = subprocess.run([sys.executable, "-m", "pathfollow.cli", command, "--help"], capture_output=True, text=True)
    assert out.returncode == 0 and "usage" in out.stdout


@pytest.mark.parametrize(
    "argv, message",
    [
        (["campbell", "rotor7", "--out", "x.png"], "unknown model 'rotor7'"),
        (["eps", "shaft", "--set", "foo=1"], "unknown parameter 'foo'"),
        (["eps", "shaft", "--set", "kappa=1"], "spans the plane"),
        (["graph", "string", "--set", "d=abc", "-o", "g.json"], "needs a number"),
        (["campbell", "shaft", "--span", "0:x", "--out", "x.png"], "A:B"),
        (["graph", "shaft", "-o", "g.txt"], ".graphml or .json"),
    ],
)
def test_bad_model_or_parameter_exits_2_with_a_clear_message(capsys, argv, message):
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_campbell_csv_is_the_diagram_exactly(tmp_path, capsys):
    import numpy as np

    import pathfollow as pf
    from problems import shaft

    path = tmp_path / "cd.csv"
    assert (
        main(
            [
                "campbell",
                "shaft",
                "--set",
                "kappa=0.1",
                "--span",
                "0:3",
                "--points",
                "31",
                "--out",
                str(path),
                "--quiet",
            ]
        )
        == 0
    )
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

    code = main(["reproduce", "--out", str(tmp_path), "--dpi", "40", "--quiet"])
    # the paper's studies come out whole: exit 0, no failure listed
    captured = capsys.readouterr()
    failures = [line for line in captured.err.splitlines() if line.startswith("  - ")]
    assert code == 0 and not failures, failures
    names = {p.name for p in tmp_path.iterdir()}
    for k in range(1, 8):
        assert any(n.startswith(f"fig{k}") and n.endswith(".png") for n in names), k
    for model in ("rotor6", "shaft", "string"):
        assert {f"{model}_graph.graphml", f"{model}_graph.json"} <= names
        g = pf.read_graph(tmp_path / f"{model}_graph.json")
        assert all(a["kind"] in ("DP", "EP") for _, a in g.nodes(data=True))
    table = captured.out
    assert "string  EP0" in table and "rotor6  DP0" in table


# ------------------------------------------------------------------ loud failure, checks before work
def test_demo_out_of_steps_exits_1_and_names_the_failure(capsys):
    assert main(["demo", "--max-steps", "3", "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "max_steps" in err and "no fold" in err


def test_demo_on_a_fine_mesh_reports_the_fold(capsys):
    # n = 2000: max|F| cannot reach 1e-10 (rounding in A u ~ eps 4 (n + 1)^2 |u| ~ 1e-8); the floor-relative test
    # converges
    assert main(["demo", "--n", "2000", "--quiet"]) == 0
    out = capsys.readouterr().out
    fold_line = next(line for line in out.splitlines() if line.startswith("fold "))
    assert abs(float(fold_line.split()[1]) - FOLD_1D) <= 3 / 2001**2  # O(h^2), constant ~1.8


def test_campbell_with_failed_branches_exits_1_naming_them(tmp_path, capsys, monkeypatch):
    import importlib

    module = importlib.import_module("pathfollow.campbell")  # (pathfollow.campbell is the function)
    real = module.campbell
    # every branch runs out of steps
    monkeypatch.setattr(module, "campbell", lambda *a, **k: real(*a, method="arclength", max_steps=2, **k))
    path = tmp_path / "cd.csv"
    assert main(["campbell", "shaft", "--span", "0:3", "--points", "11", "--out", str(path), "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "branch 0" in err and "max_steps" in err
    assert path.exists()  # what was computed is still written


def test_eps_with_an_unconverged_ep_exits_1(capsys, monkeypatch):
    import pathfollow.epsearch as module

    real = module.find_eps

    def spoiled(*a, **k):
        found = real(*a, **k)
        found[0].status, found[0].message = "not_converged", "spoiled by the test"
        return found

    monkeypatch.setattr(module, "find_eps", spoiled)
    assert main(["eps", "shaft", "--set", "mu1=0", "--set", "mu2=0", "--quiet"]) == 1
    assert "not_converged" in capsys.readouterr().err


def test_graph_failures_name_failed_eps_dps_and_cuts():
    import networkx as nx

    from pathfollow.cli import _graph_failures

    g = nx.MultiDiGraph()
    g.add_node("EP0", kind="EP", status="converged", flagged=False)
    g.add_node("EP1", kind="EP", status="converged", flagged=True)
    g.add_node("EP2", kind="EP", status="diverged", flagged=False)
    g.add_edge("EP0", "EP0", key="ray_Im", kind="ray", status="completed")
    g.add_edge("EP0", "EP2", key="segment_Re", kind="branch_cut", status="failed", message="too many restarts")
    g.add_node("DP0", kind="DP", status="not_found", note="Newton failed")
    g.add_node("DP1", kind="DP", status="no_ep_predicted", note="no real solution")
    failures = _graph_failures(g)
    assert len(failures) == 3  # a flagged EP is a warning, not a failure
    assert any("EP2" in f and "diverged" in f for f in failures) and any("too many restarts" in f for f in failures)
    assert any("DP0" in f and "Newton failed" in f for f in failures)


@pytest.mark.parametrize(
    "argv, message",
    [
        (["campbell", "shaft", "--points", "0", "--out", "x.csv"], "--points"),
        (["campbell", "shaft", "--points", "-5", "--out", "x.csv"], "--points"),
        (["campbell", "shaft", "--set", "Omega=1", "--out", "x.csv"], "swept parameter"),
        (["campbell", "shaft", "--span", "3:0", "--out", "x.csv"], "A < B"),
        (["campbell", "shaft", "--out", "no/such/dir/x.csv"], "does not exist"),
        (["graph", "shaft", "-o", "no/such/dir/g.json"], "does not exist"),
        (["demo", "--save", "no/such/dir/b.json"], "does not exist"),
        (["demo", "--save", "b.txt"], ".npz or .json"),
        (["demo", "-o", "no/such/dir/b.png"], "does not exist"),
        (["demo", "--model", "lorenz", "-o", "f.jpg"], ".png"),
        (["demo", "--model", "catalytic", "--save", "no/such/dir/b.json"], "does not exist"),
        (["demo", "--model", "lorenz", "--n", "50"], "Bratu demo only"),
        (["demo", "--model", "brusselator", "--max-steps", "0"], "--max-steps"),
        (["reproduce", "--out", "no/such/dir"], "does not exist"),
        (["eps", "shaft", "--window", "0:inf"], "finite"),
    ],
)
def test_bad_input_is_refused_before_any_work(capsys, monkeypatch, tmp_path, argv, message):
    import importlib

    monkeypatch.chdir(tmp_path)

    def no_work(*a, **k):
        raise AssertionError("computed before checking the input")

    for module, name in (("campbell", "campbell"), ("epsearch", "find_eps"), ("graph", "singularity_graph")):
        monkeypatch.setattr(importlib.import_module(f"pathfollow.{module}"), name, no_work)
    assert main(argv) == 2
    assert message in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_a_huge_window_is_computed_not_refused(capsys):
    # the branches' steps are fractions of the range: a range of 1e9 gives an answer (or says per DP why not)
    code = main(["eps", "shaft", "--window", "0:1e9", "--quiet"])
    err = capsys.readouterr().err
    assert code in (0, 1) and "internal error" not in err and "Traceback" not in err


def test_an_extreme_perturbation_fails_per_dp_with_exit_1(capsys):
    # delta = 1e6 drives every predicted EP far away: the search ends, names each DP that failed, exits 1
    code = main(["eps", "rotor6", "--set", "delta=1e6", "--quiet"])
    err = capsys.readouterr().err
    assert code == 1 and "Traceback" not in err and "not_found" in err


# ------------------------------------------------------------------ pathfollow demo --model: Hopf points and curves
def _numbers(line: str) -> dict[str, float]:
    """``name = value`` pairs of a printed line."""
    import re

    return {k: float(v) for k, v in re.findall(r"([A-Za-z_][A-Za-z0-9_]*) = (-?[0-9.]+(?:e[-+]?[0-9]+)?)", line)}


def _lines(out: str, start: str) -> list[str]:
    return [line.strip() for line in out.splitlines() if line.strip().startswith(start)]


def test_demo_brusselator_prints_its_hopf_point_and_curve_in_closed_form(capsys, tmp_path):
    assert main(["demo", "--model", "brusselator", "--quiet", "-o", str(tmp_path / "b.png")]) == 0
    out = capsys.readouterr().out
    (hopf,) = _lines(out, "hopf ")
    h = _numbers(hopf)  # A = 1: B = 1 + A^2, omega = A, l1 = -(A^2 + 2) / (2 A (2 A^2 + 1))
    assert abs(h["B"] - 2) <= 1e-10 and abs(h["omega"] - 1) <= 1e-10 and abs(h["l1"] + 0.5) <= 1e-10
    assert "supercritical" in hopf
    (curve,) = _lines(out, "closed form B = 1 + A^2")
    assert float(curve.split()[-1]) <= 1e-10
    assert "codimension-two points: none" in out and out.count("status completed") == 2
    assert (tmp_path / "b.png").stat().st_size > 10_000


def test_demo_lorenz_prints_a_subcritical_hopf_point_and_its_curve(capsys):
    import numpy as np

    from problems.lorenz import first_lyapunov

    assert main(["demo", "--model", "lorenz", "--quiet"]) == 0
    out = capsys.readouterr().out
    (hopf,) = _lines(out, "hopf ")
    h = _numbers(hopf)
    s, b = 10.0, 8 / 3
    assert abs(h["r"] - s * (s + b + 3) / (s - b - 1)) <= 1e-10  # 470/19
    assert abs(h["omega"] - np.sqrt(2 * s * b * (s + 1) / (s - b - 1))) <= 1e-10
    assert abs(h["l1"] / first_lyapunov(b, s) - 1) <= 1e-8 and "subcritical" in hopf
    (curve,) = _lines(out, "closed form r = ")
    assert float(curve.split()[-1]) <= 1e-10 and "codimension-two points: none" in out


def test_demo_catalytic_prints_matconts_codimension_two_points(capsys, tmp_path):
    from problems.catalytic import CODIM2, MATCONT_EQUILIBRIA

    assert main(["demo", "--model", "catalytic", "--quiet", "--save", str(tmp_path / "b.npz")]) == 0
    out = capsys.readouterr().out
    branch = [_numbers(line)["q2"] for line in out.splitlines() if line.startswith(("hopf ", "fold "))]
    assert [abs(q2 - ref[1]) <= 1e-6 for q2, ref in zip(branch, MATCONT_EQUILIBRIA)] == [True] * 4  # 6 digits
    for kind, references in CODIM2.items():
        printed = [_numbers(line) for line in _lines(out, kind + " ")]
        assert len(printed) >= len(references), kind  # (the BT points are printed for both curves)
        for q2, k, data in references:
            match = [p for p in printed if abs(p["q2"] - q2) <= 1e-8 and abs(p["k"] - k) <= 1e-8]
            assert match, (kind, q2, k)
            assert all(abs(match[0][key] - value) <= 1e-8 for key, value in data.items()), (kind, match[0])
    assert (tmp_path / "b.npz").exists()


def test_demo_hopf_model_out_of_steps_exits_1_and_names_the_failures(capsys):
    assert main(["demo", "--model", "catalytic", "--max-steps", "5", "--quiet"]) == 1
    err = capsys.readouterr().err
    assert "max_steps" in err and "expected 2 hopf point(s)" in err


def test_demo_bratu_figure(tmp_path, capsys):
    assert main(["demo", "--n", "50", "--quiet", "-o", str(tmp_path / "bratu.png")]) == 0
    assert (tmp_path / "bratu.png").stat().st_size > 10_000 and "figure written" in capsys.readouterr().out


def test_demo_unknown_model_exits_2():
    with pytest.raises(SystemExit) as info:
        main(["demo", "--model", "rossler"])
    assert info.value.code == 2


def test_rotor_command_in_engineering_units(tmp_path, capsys):
    """The textbook rotor 5.9.1 from a matrix file: the diagram in rev/min and Hz, its frequencies at 4000 rev/min
    those of numpy eig of the companion matrix over 2 pi, the first 1x critical speed where the lowest frequency
    (eig, root by brentq) equals the speed; the built-in name gives the whirl too."""
    import numpy as np
    from scipy.optimize import brentq

    import pathfollow as pf
    from pathfollow.interop import save_rotor
    from problems import fe_rotor

    rotor = fe_rotor.friswell_5_9_1()
    M, C, K = rotor.matrices()
    path = save_rotor(tmp_path / "rotor.npz", M=M, K=K, C=C, G=rotor.G)
    out = tmp_path / "campbell.npz"
    assert main(["rotor", str(path), "--modes", "4", "--points", "41", "--out", str(out), "--quiet"]) == 0
    printed = capsys.readouterr().out
    cd = pf.CampbellDiagram.load(out)
    fam = pf.QuadraticFamily(M, lambda Omega: C + Omega * rotor.G, K)
    lam = companion_eigenvalues(fam, {"Omega": fe_rotor.rpm(4000)})
    assert np.allclose(np.sort([b.frequency[-1] for b in cd.branches]), np.sort(lam.imag[lam.imag > 0])[:4], rtol=1e-8)
    lowest = lambda w: np.sort((z := companion_eigenvalues(fam, {"Omega": w})).imag[z.imag > 0])[0] - w
    critical = brentq(lowest, 1.0, fe_rotor.rpm(4000), xtol=1e-12) * 60 / (2 * np.pi)
    line = next(x for x in printed.splitlines() if "critical speed 1x" in x)
    assert abs(float(line.split(":")[1].split()[0]) - critical) <= 1e-4 * critical
    assert f"{np.sort(lam.imag[lam.imag > 0])[0] / (2 * np.pi):.6g}" in printed
    assert (
        main(["rotor", "friswell-5.9.1", "--modes", "2", "--points", "11", "--out", str(tmp_path / "c.png"), "--quiet"])
        == 0
    )
    assert "backward" in capsys.readouterr().out


@pytest.mark.parametrize(
    "argv, message",
    [
        (["rotor", "nowhere.npz", "--out", "c.png"], "neither a textbook rotor"),
        (["rotor", "friswell-5.9.1", "--modes", "0", "--out", "c.png"], "--modes"),
        (["rotor", "friswell-5.9.1", "--harmonics", "1,x", "--out", "c.png"], "--harmonics"),
    ],
)
def test_rotor_command_refuses_bad_input(capsys, argv, message):
    assert main(argv) == 2
    assert message in capsys.readouterr().err
