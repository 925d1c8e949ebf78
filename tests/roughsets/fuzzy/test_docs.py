"""docs/roughsets.md's section on fuzzy-rough sets is checked: its example runs and prints what
its comments say, and its parameter tables are the estimators' own."""

import inspect
import re
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[3] / "docs" / "roughsets.md"
TITLE = "## Fuzzy-rough sets (`roughsets.fuzzy`)"


def section() -> str:
    text = DOC.read_text(encoding="utf-8")
    start = text.index(TITLE)
    end = text.find("\n## ", start + len(TITLE))
    return text[start:] if end < 0 else text[start:end]


@pytest.mark.parametrize("block", re.findall(r"```python\n(.*?)```", section(), re.S))
def test_examples_run(block, capsys):
    exec(compile(block, str(DOC), "exec"), {})
    out = capsys.readouterr().out
    for comment in re.findall(r"print\(.*?\)\s+# (.+)", block):
        assert comment.strip() in out, (comment, out)


def rows(heading: str) -> dict[str, str]:
    text = section()
    part = text[text.index(heading):]
    out = {}
    for line in part.splitlines()[1:]:
        m = re.match(r"\| `(\w+)` \| ([^|]+) \|", line)
        if m:
            out[m.group(1)] = m.group(2).strip()
        elif out and not line.startswith("|"):
            break
    return out


@pytest.mark.parametrize("name", ["FRNNClassifier", "POSNNClassifier", "FRNNOClassifier",
                                  "FuzzyRoughSelector", "FuzzyRoughInstanceSelector"])
def test_parameter_tables_are_the_code(name):
    pytest.importorskip("sklearn")
    from roughnav.roughsets import fuzzy

    params = inspect.signature(getattr(fuzzy, name)).parameters
    table = rows(f"`{name}` parameters")
    assert list(table) == list(params)
    for p, cell in table.items():
        assert cell == f"`{params[p].default!r}`".replace("'", '"'), (name, p)
