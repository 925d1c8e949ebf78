"""docs/roughsets.md's section on fuzzy-rough sets is checked: its example runs and prints what
its comments say, and its parameter tables are the estimators' own."""

import inspect
import re

import pytest

from tests.docsections import DOCS, rows, section

DOC = DOCS / "roughsets.md"
TITLE = "## Fuzzy-rough sets (`roughsets.fuzzy`)"


@pytest.mark.parametrize("block", re.findall(r"```python\n(.*?)```", section(DOC, TITLE), re.S))
def test_examples_run(block, capsys):
    exec(compile(block, str(DOC), "exec"), {})
    out = capsys.readouterr().out
    for comment in re.findall(r"print\(.*?\)\s+# (.+)", block):
        assert comment.strip() in out, (comment, out)


@pytest.mark.parametrize("name", ["FRNNClassifier", "POSNNClassifier", "FRNNOClassifier",
                                  "FuzzyRoughSelector", "FuzzyRoughInstanceSelector"])
def test_parameter_tables_are_the_code(name):
    pytest.importorskip("sklearn")
    from roughnav.roughsets import fuzzy

    params = inspect.signature(getattr(fuzzy, name)).parameters
    table = rows(section(DOC, TITLE), f"`{name}` parameters")
    assert list(table) == list(params)
    for p, cell in table.items():
        assert cell == f"`{params[p].default!r}`".replace("'", '"'), (name, p)
