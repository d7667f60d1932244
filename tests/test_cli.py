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
