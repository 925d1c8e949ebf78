"""The package's import graph (issue 20): no cycle between modules of src/ — counting the
imports inside functions too, so a lazy import cannot hide one — and none between the rough-set
families (roughsets' subpackages import one way); no private name imported across modules.
Imports under ``if TYPE_CHECKING:`` are for annotations only and never run."""

from __future__ import annotations

import ast
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "roughnav"


def module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _type_checking(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING")


def runtime_imports(tree: ast.AST) -> list[ast.Import | ast.ImportFrom]:
    out: list[ast.Import | ast.ImportFrom] = []

    def visit(node: ast.AST) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _type_checking(child):
                for c in child.orelse:
                    visit(c)
                continue
            if isinstance(child, ast.Import | ast.ImportFrom):
                out.append(child)
            visit(child)

    visit(tree)
    return out


def graph() -> dict[str, set[str]]:
    modules = {module_name(p): p for p in PACKAGE.rglob("*.py")}
    edges: dict[str, set[str]] = {m: set() for m in modules}
    for mod, path in modules.items():
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        for node in runtime_imports(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                base = node.module or ""
                if node.level:
                    base = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1]
                                    + ([node.module] if node.module else []))
                # `from pkg import sub` imports the submodule pkg.sub when there is one
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base
                           for a in node.names]
            for t in targets:
                while t and t not in modules:
                    t = t.rpartition(".")[0]
                if t and t != mod:
                    edges[mod].add(t)
                    # importing a.b.c runs a/__init__ and a/b/__init__ first
                    parent = t.rpartition(".")[0]
                    while parent:
                        if parent in modules and parent != mod and not mod.startswith(parent + "."):
                            edges[mod].add(parent)
                        parent = parent.rpartition(".")[0]
    return edges


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            strong(v)
    return out


def test_no_import_cycle_between_modules():
    assert cycles(graph()) == []


def test_the_rough_set_families_import_one_way():
    families: dict[str, set[str]] = {}
    for mod, targets in graph().items():
        parts = mod.split(".")
        if parts[:2] != ["roughnav", "roughsets"] or len(parts) < 4:
            continue  # the families are the subpackages; the package's face re-exports them
        for t in targets:
            tp = t.split(".")
            if tp[:2] == ["roughnav", "roughsets"] and len(tp) >= 3 and tp[2] != parts[2]:
                families.setdefault(parts[2], set()).add(tp[2])
    assert cycles(families) == [], families


def test_no_private_name_is_imported_across_modules():
    found = []
    for path in PACKAGE.rglob("*.py"):
        for node in runtime_imports(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("roughnav"):
                found += [f"{path.relative_to(SRC)}:{node.lineno} {a.name}" for a in node.names
                          if a.name.startswith("_") and not a.name.startswith("__")
                          and f"{node.module}.{a.name}" not in {module_name(p) for p in
                                                                PACKAGE.rglob("*.py")}]
    assert found == []


def test_the_graph_sees_a_lazy_import():
    """The checker itself: a function-level import is an edge (rules.model's old lazy import of
    the prediction module would be one)."""
    tree = ast.parse("def f():\n    from roughnav.roughsets.rules import voting\n")
    assert [n.module for n in runtime_imports(tree)] == ["roughnav.roughsets.rules"]
