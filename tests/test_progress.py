"""Progress bars: on stderr when asked (or on a terminal), never with progress=False / --quiet.

The references are the streams themselves: a pseudo-terminal for the command line (tqdm's bar
text on it), a captured stderr for the library.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import pathfollow as pf
from problems import paper

ROOT = Path(__file__).resolve().parents[1]


def _shaft_search(progress):
    spec = paper.MODELS["shaft"]
    fixed = {**spec["fixed"], "mu1": 0.0, "mu2": 0.0}
    return pf.find_eps(spec["family"](), spec["plane"], fixed, spec["window"], progress=progress)


def test_find_eps_draws_a_bar_when_asked(capsys):
    found = _shaft_search(True)
    assert len(found) > 0
    assert "EPs from DPs" in capsys.readouterr().err


def test_find_eps_is_silent_when_told(capsys):
    _shaft_search(False)
    assert capsys.readouterr().err == ""


def test_continuation_bar_follows_the_setting(capsys):
    pf.continuation(lambda x, p: x - p, [0.0], 0.0, (0, 1), ds=0.1, progress=True)
    assert "continuation" in capsys.readouterr().err
    pf.continuation(lambda x, p: x - p, [0.0], 0.0, (0, 1), ds=0.1, progress=False)
    pf.continuation(lambda x, p: x - p, [0.0], 0.0, (0, 1), ds=0.1)  # stderr captured: not a terminal
    assert capsys.readouterr().err == ""


def _stderr_on_a_terminal(argv: list[str]) -> str:
    """What the command writes to stderr when stderr is a pseudo-terminal (stdout a pipe)."""
    pty = pytest.importorskip("pty")
    fcntl, termios, struct = pytest.importorskip("fcntl"), pytest.importorskip("termios"), pytest.importorskip("struct")
    master, slave = pty.openpty()
    fcntl.ioctl(slave, termios.TIOCSWINSZ, struct.pack("HHHH", 40, 100, 0, 0))  # a new pty is 0 columns wide
    env = dict(os.environ)
    proc = subprocess.Popen(
        [sys.executable, "-m", "pathfollow.cli", *argv], cwd=ROOT, stdout=subprocess.PIPE, stderr=slave, env=env
    )
    os.close(slave)
    chunks = []
    while True:
        try:
            data = os.read(master, 4096)
        except OSError:  # EIO: the child closed the terminal
            break
        if not data:
            break
        chunks.append(data)
    proc.communicate(timeout=120)
    os.close(master)
    assert proc.returncode == 0
    return b"".join(chunks).decode(errors="replace")


def test_the_command_draws_a_bar_on_a_terminal_and_none_with_quiet():
    assert "continuation" in _stderr_on_a_terminal(["demo", "--n", "300"])
    assert "continuation" not in _stderr_on_a_terminal(["demo", "--n", "300", "--quiet"])


def test_the_command_draws_no_bar_into_a_pipe():
    out = subprocess.run(
        [sys.executable, "-m", "pathfollow.cli", "demo", "--n", "300"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0 and out.stderr == ""
