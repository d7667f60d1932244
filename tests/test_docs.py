"""The API reference (docs/api) documents every public name, every public name's docstring has examples
(run as doctests by ``python -m pytest``), and CI builds the documentation as the README says."""

import inspect
import re
from pathlib import Path

import pathfollow as pf

ROOT = Path(__file__).parent.parent
API = ROOT / "docs" / "api"


def test_every_public_name_is_in_the_reference():
    text = "\n".join(p.read_text() for p in API.glob("*.rst"))
    documented = re.findall(r"^\.\. auto(?:function|class|exception|module):: (?:pathfollow\.)?(\w+)$", text, re.M)
    assert sorted(set(pf.__all__) - set(documented)) == []


def test_every_public_name_has_examples():
    examples = {name: inspect.getdoc(getattr(pf, name)).partition("Examples\n--------\n")[2] for name in pf.__all__}
    missing = [name for name, text in examples.items() if ">>> " not in text]
    assert missing == []


def test_ci_builds_the_documentation_with_the_readme_command():
    block = (ROOT / "README.md").read_text().split("## Documentation\n\n```bash\n")[1].split("```")[0]
    command = block.split("&&")[-1].strip()
    assert command.startswith("python -m sphinx -W") and command in (ROOT / ".ci" / "run").read_text()
