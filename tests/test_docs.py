"""The README's and the user guide's Python snippets run as they stand (docs are tests too)."""
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCUMENTS = ["README.md", "docs/user_guide.md", "docs/dynamics.md"]


def python_blocks(path):
    return re.findall(r"```python\n(.*?)```", (ROOT / path).read_text(), flags=re.S)


@pytest.mark.parametrize("document", DOCUMENTS)
def test_snippets_run(document, tmp_path, monkeypatch):
    blocks = python_blocks(document)
    assert blocks, f"{document} has no python snippet"
    monkeypatch.chdir(tmp_path)
    namespace = {}
    for block in blocks:  # snippets of one document build on each other
        exec(compile(block, document, "exec"), namespace)


def test_readme_starts_with_the_two_setup_commands():
    text = (ROOT / "README.md").read_text()
    commands = re.findall(r"```bash\n(.*?)\n```", text, flags=re.S)
    assert "bondframe verify" in commands[0] and "pip install" in commands[0]
    assert "pytest" in commands[1] and "pip install" in commands[1]
