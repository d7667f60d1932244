"""``pathfollow boundary``: the shaft's flutter lines ``beta = mu (2 - Omega)`` and ``beta = -mu (2 + Omega)``
(closed form, see ``test_stability_boundary.py``) as JSON and PNG, and its usage errors (exit 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from pathfollow.cli import main

SHAFT = [
    "boundary",
    "shaft",
    "--plane",
    "Omega,beta",
    "--set",
    "kappa=0",
    "--set",
    "mu1=0.2",
    "--set",
    "mu2=0.2",
    "--range",
    "Omega=0:4",
    "--range",
    "beta=-1:1",
    "--grid",
    "21,21",
    "--quiet",
]


def test_boundary_json_holds_the_closed_form_lines(tmp_path, capsys):
    out = tmp_path / "b.json"
    assert main([*SHAFT, "-o", str(out)]) == 0
    assert "3 flutter and 0 divergence curves, 2 EP(s)" in capsys.readouterr().out
    data = json.loads(out.read_text())
    assert data["status"] == "completed" and data["fixed"]["mu1"] == 0.2
    for c in data["curves"]:
        O, b = np.array(c["params"]["Omega"]), np.array(c["params"]["beta"])
        assert min(np.max(np.abs(b - 0.2 * (2 - O))), np.max(np.abs(b + 0.2 * (2 + O)))) <= 1e-10


def test_boundary_png(tmp_path):
    out = tmp_path / "b.png"
    assert main([*SHAFT, "-o", str(out)]) == 0 and out.stat().st_size > 1000


@pytest.mark.parametrize(
    "extra, message",
    [
        (["--plane", "Omega,Omega"], "two different parameters"),
        (["--plane", "Omega,beta", "--set", "beta=1"], "--range NAME=A:B"),
        (["--plane", "Omega,beta"], "--range beta=A:B"),
        (["--plane", "Omega,beta", "--range", "beta=1:0"], "increasing"),
        (["--plane", "Omega,beta", "--range", "beta=-1:1", "--grid", "a,b"], "NX,NY"),
        (["--plane", "Omega,beta", "--range", "beta=-1:1", "--grid", "5"], "NX,NY"),  # was an internal IndexError
        (["--plane", "Omega,beta", "--range", "beta=-1:1", "--grid", "5,5,5"], "NX,NY"),  # was run on 5 x 5
    ],
)
def test_boundary_usage_errors(tmp_path, capsys, extra, message):
    assert main(["boundary", "shaft", *extra, "-o", str(tmp_path / "b.json")]) == 2
    assert message in capsys.readouterr().err
