"""The API reference (docs/api) documents every public name, and every public name's docstring has examples
(run as doctests by ``python -m pytest``)."""

import inspect
import re
from pathlib import Path

import pathfollow as pf

API = Path(__file__).parent.parent / "docs" / "api"


def test_every_public_name_is_in_the_reference():
    text = "\n".join(p.read_text() for p in API.glob("*.rst"))
    documented = re.findall(r"^\.\. auto(?:function|class|exception|module):: (?:pathfollow\.)?(\w+)$", text, re.M)
    assert sorted(set(pf.__all__) - set(documented)) == []


def test_every_public_name_has_examples():
    examples = {name: inspect.getdoc(getattr(pf, name)).partition("Examples\n--------\n")[2] for name in pf.__all__}
    missing = [name for name, text in examples.items() if ">>> " not in text]
    assert missing == []
