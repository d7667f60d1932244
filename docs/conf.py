"""Sphinx configuration: the API reference from the docstrings, the README, and the notebooks as stored."""

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))  # pathfollow and problems from this checkout, installed or not

import pathfollow  # noqa: E402

project = "pathfollow"
release = version = pathfollow.__version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "myst_nb"]
exclude_patterns = ["_build", "notebooks/.ipynb_checkpoints"]

autodoc_member_order = "bysource"
autodoc_typehints = "description"
autodoc_typehints_description_target = "documented"  # types for the parameters the docstrings describe
napoleon_google_docstring = False
napoleon_numpy_docstring = True

# The notebooks are committed without outputs (tests/test_notebooks.py runs them): the pages show their
# code and text; executing them here would repeat the test suite's work.
nb_execution_mode = "off"

html_theme = "alabaster"
html_title = f"pathfollow {release}"
