"""The fuzzy family's place in the engine: imports flow one way (fuzzy imports numpy, scipy,
scikit-learn for its estimators and roughnav.errors; of the rest of roughnav only the command
line and the package's lazy attribute name it), and its math imports without scikit-learn."""

import ast
import json
import subprocess
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[3] / "src" / "roughnav"


def imported(path: Path) -> set[str]:
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
    return out


def test_fuzzy_imports_only_errors_of_roughnav():
    for path in (SRC / "roughsets" / "fuzzy").glob("*.py"):
        ours = {m for m in imported(path) if m.startswith("roughnav")}
        assert ours <= {"roughnav.errors"} | {m for m in ours
                                              if m.startswith("roughnav.roughsets.fuzzy")}, path


def test_nothing_of_the_engine_imports_fuzzy():
    for path in SRC.rglob("*.py"):
        if "fuzzy" in path.parts or path.parent.name == "cli":
            continue
        names = imported(path)
        assert not any(m.startswith("roughnav.roughsets.fuzzy") for m in names), path


def test_the_math_imports_without_scikit_learn_and_the_engine_without_fuzzy():
    code = (
        "import json, sys\n"
        "import roughnav.roughsets\n"
        "a = 'roughnav.roughsets.fuzzy' in sys.modules\n"
        "import roughnav.roughsets.fuzzy as f\n"
        "f.dependency([[0.0], [1.0]], [0, 1])\n"
        "b = [m for m in ('sklearn',) if m in sys.modules]\n"
        "import roughnav.roughsets as r\n"
        "print(json.dumps([a, b, r.fuzzy is f]))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr[-2000:]
    assert json.loads(res.stdout.strip().splitlines()[-1]) == [False, [], True]
