"""Shared by the tests and the doctests of ``pathfollow``: figures drawn headless and closed after each test."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402


@pytest.fixture(autouse=True)
def _close_figures():
    """Every test's figures closed after it (matplotlib warns past 20 open figures, and warnings are errors)."""
    yield
    plt.close("all")
