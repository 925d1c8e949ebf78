"""README's Python examples (and docs/experiments.md's) run, and the values their comments show
are what they give. docs/sim.md and docs/roughsets.md have their own tests.

A line `expression   # value…` (not an assignment; the comment starting like a repr) must give
a value whose repr starts the comment, so the README cannot drift from the code.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
DOCS = ["README.md", "docs/experiments.md"]
# Examples needing an optional extra run where it is installed.
OPTIONAL = {"sb3_contrib": "deep", "stable_baselines3": "deep", "ray": "distributed"}
# A comment that shows a value starts like a repr: a number, a bracket, a quote, a constructor.
VALUE = re.compile(r"""[-\d\[({'"]|[A-Za-z_]\w*\(|(True|False|None)\b""")
BLOCKS = [
    (doc, block)
    for doc in DOCS
    for block in re.findall(r"```python\n(.*?)```", (ROOT / doc).read_text("utf-8"), flags=re.S)
]


def test_readme_has_python_examples():
    assert any(doc == "README.md" for doc, _ in BLOCKS)


@pytest.mark.parametrize(("doc", "block"), BLOCKS, ids=[f"{d}-{i}" for i, (d, _) in enumerate(BLOCKS)])
def test_doc_example_runs(doc, block, tmp_path, monkeypatch):
    for module, extra in OPTIONAL.items():
        if re.search(rf"^\s*(from|import) {module}\b", block, flags=re.M):
            pytest.importorskip(module, reason=f"needs roughnav[{extra}]")
    monkeypatch.chdir(tmp_path)  # examples that write files write them here
    namespace: dict = {}
    for stmt in ast.parse(block).body:
        code = ast.get_source_segment(block, stmt)
        line = block.splitlines()[stmt.end_lineno - 1]
        comment = line.split("#", 1)[1].strip() if "#" in line else ""
        if isinstance(stmt, ast.Expr) and VALUE.match(comment):
            value = eval(compile(ast.Expression(stmt.value), doc, "eval"), namespace)
            assert comment.startswith(repr(value)), (code, repr(value), comment)
        else:
            exec(compile(ast.Module([stmt], []), doc, "exec"), namespace)
