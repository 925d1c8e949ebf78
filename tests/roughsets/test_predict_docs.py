"""docs/roughsets.md's section on prediction is checked, not trusted: its examples run, and its
tables of voting methods and of RoughSetClassifier's parameters are the code's."""

import inspect
import re
from pathlib import Path

import pytest

from roughnav.roughsets.rules.voting import VOTING
from tests.docsections import DOCS, rows, section

ROOT = Path(__file__).resolve().parents[2]
DOC = DOCS / "roughsets.md"
TITLE = "## Prediction, rule quality, LEM2 and scikit-learn"


@pytest.mark.parametrize("block", re.findall(r"```python\n(.*?)```", section(DOC, TITLE), re.S))
def test_examples_run(block, tmp_path, monkeypatch, capsys):
    if "sklearn" in block:
        pytest.importorskip("sklearn")
    monkeypatch.chdir(tmp_path)
    block = block.replace('"tests/roughsets/data/', f'"{ROOT}/tests/roughsets/data/')
    exec(compile(block, str(DOC), "exec"), {})
    out = capsys.readouterr().out
    for comment in re.findall(r"print\(.*?\)\s+# (.+)", block):  # printed values as documented
        for piece in comment.split("; "):
            assert piece.strip() in out, (piece, out)


def test_voting_table_is_the_code():
    assert list(rows(section(DOC, TITLE), "| `voting` |")) == list(VOTING)


def test_parameter_table_is_the_code():
    pytest.importorskip("sklearn")
    from roughnav.roughsets.classify.sklearn import RoughSetClassifier

    params = inspect.signature(RoughSetClassifier).parameters
    table = rows(section(DOC, TITLE), "`RoughSetClassifier` parameters")
    assert list(table) == list(params)
    for name, cell in table.items():
        assert cell == f"`{params[name].default!r}`".replace("'", '"'), name


def test_classify_example_prints_what_is_documented(capsys, monkeypatch):
    from roughnav.cli import main

    text = section(DOC, TITLE)
    block = text[text.index("$ roughnav classify tests/"):]
    block = block[:block.index("```")]
    command, *shown = block.splitlines()
    shown = [ln for ln in shown if ln.strip() != "..." and not ln.startswith("$ ")]
    monkeypatch.chdir(ROOT)
    with pytest.raises(SystemExit) as exc:
        main([*command.split()[2:], "--quiet"])  # after "$ roughnav"
    assert exc.value.code == 0
    out = capsys.readouterr().out.splitlines()
    assert out[:len(shown)] == shown
