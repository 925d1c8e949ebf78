"""`roughnav reduce`: the reduct-search guards and greedy measures (issue 11, point 5), and a count
column giving each row's multiplicity."""

import json

import numpy as np
import pytest

from roughnav.cli import main
from roughnav.roughsets import (
    DecisionTable,
    ReductSearch,
    core,
    greedy_reduct,
    is_reduct,
    search_reducts,
)


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main(args)
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def write(path, x, d, names):
    path.write_text(",".join(names) + "\n" + "\n".join(
        ",".join(map(str, [*r, v])) for r, v in zip(x.tolist(), d.tolist(), strict=True)) + "\n")
    return path


@pytest.fixture(scope="module")
def wide(tmp_path_factory):
    """30 random attributes over 40 objects: tens of thousands of reducts."""
    rng = np.random.default_rng(3)
    x, d = rng.integers(0, 3, size=(40, 30)), rng.integers(0, 2, size=40)
    p = write(tmp_path_factory.mktemp("wide") / "wide.csv", x, d, [f"a{j}" for j in range(30)] + ["d"])
    return p, DecisionTable.from_arrays(x, d)


def test_a_cut_search_still_gives_the_core_and_a_greedy_reduct(wide, capsys):
    path, t = wide
    code, out, _ = run(["reduce", str(path), "-d", "d", "--max-reducts", "3", "--json",
                        "--rules", "none"], capsys)
    obj = json.loads(out)
    assert code == 0 and not obj["search_complete"] and obj["search_cut"] == "max_reducts"
    assert "max_reducts=3" in obj["search_message"] and len(obj["reducts"]) == 3
    assert obj["core"] == core(t) and obj["discernibility_function"] is None
    assert obj["greedy_reduct"] == greedy_reduct(t) and all(is_reduct(t, r) for r in obj["reducts"])
    code, out, _ = run(["reduce", str(path), "-d", "d", "--time-limit", "1e-9", "--quality",
                        "entropy"], capsys)
    assert code == 0 and "stopped early: the exact reduct search stopped at its time limit" in out
    greedy = greedy_reduct(t, quality="entropy")
    assert "greedy reduct, quality entropy: {" + ", ".join(greedy) + "}" in out
    code, out, _ = run(["reduce", str(path), "-d", "d", "--max-reducts", "1", "--json"], capsys)
    obj = json.loads(out)  # rules on the shortest reduct known: the one found or the greedy one
    assert obj["rules_reduct"] == min(obj["reducts"][0], obj["greedy_reduct"], key=len)


def test_a_complete_search_says_so(wide, capsys):
    path = wide[0]
    outcome = search_reducts(DecisionTable.from_file(path, decision="d"), max_reducts=None)
    assert isinstance(outcome, ReductSearch) and outcome.complete
    code, out, _ = run(["reduce", str(path), "-d", "d", "--json", "--rules", "none",
                        "--max-reducts", str(outcome.n_found)], capsys)
    obj = json.loads(out)
    assert code == 0 and obj["search_complete"] and obj["search_cut"] is None and obj["greedy_reduct"] is None
    assert len(obj["reducts"]) == outcome.n_found == obj["reducts_found"]


@pytest.mark.parametrize(("quality", "epsilon"), [("gini", 0.0), ("entropy", 0.2), ("dependency", 0.5)])
def test_greedy_measures_are_the_librarys(wide, capsys, quality, epsilon):
    path, t = wide
    code, out, _ = run(["reduce", str(path), "-d", "d", "--search", "greedy", "--quality", quality,
                        "--epsilon", str(epsilon), "--json", "--rules", "none"], capsys)
    obj = json.loads(out)
    assert code == 0 and obj["quality"] == quality and obj["epsilon"] == epsilon
    assert obj["reducts"] == [greedy_reduct(t, quality=quality, epsilon=epsilon)]
    assert obj["core"] == core(t)


@pytest.mark.parametrize(("args", "needle"), [
    (["--search", "greedy", "--time-limit", "5"], "bound the exact search"),
    (["--epsilon", "0.1"], "add --search greedy"),
    (["--epsilon", "1"], "Invalid value for '--epsilon'"),
    (["--time-limit", "0"], "Invalid value for '--time-limit'"),
    (["--max-reducts", "0"], "Invalid value for '--max-reducts'"),
    (["--quality", "gain"], "Invalid value for '--quality'"),
])
def test_bad_search_options(wide, capsys, args, needle):
    code, out, err = run(["reduce", str(wide[0]), "-d", "d", *args], capsys)
    assert code == 2 and out == "" and err.count("\n") == 1 and needle in err, err


# ------------------------------------------------------------------ a count column
def test_counts_weigh_objects_as_repeated_rows(tmp_path, capsys):
    rng = np.random.default_rng(5)
    x, d = rng.integers(0, 3, size=(30, 4)), rng.integers(0, 3, size=30)
    w = rng.integers(0, 4, size=30)
    names = ["a", "b", "c", "e", "D"]
    counted = tmp_path / "counted.csv"
    counted.write_text(",".join([*names, "support"]) + "\n" + "\n".join(
        ",".join(map(str, [*r, v, k])) for r, v, k in zip(x.tolist(), d.tolist(), w.tolist(),
                                                         strict=True)) + "\n")
    repeated = write(tmp_path / "repeated.csv", np.repeat(x, w, axis=0), np.repeat(d, w), names)
    for kind in ("possible", "certain", "generalized"):
        _, out, _ = run(["reduce", str(counted), "-d", "D", "--count", "support", "--json",
                         "--rules", kind], capsys)
        a = json.loads(out)
        _, out, _ = run(["reduce", str(repeated), "-d", "D", "--json", "--rules", kind], capsys)
        b = json.loads(out)
        assert a["rows"] == int((w > 0).sum()) and a["rows_with_count_0"] == int((w == 0).sum())
        for key in ("objects", "positive_region_size", "dependency", "core", "reducts", "rules",
                    "reduced_table", "consistent"):
            assert a[key] == b[key], (kind, key)
    _, text, _ = run(["reduce", str(counted), "-d", "D", "--count", "support"], capsys)
    assert f"{int(w.sum())} objects in {int((w > 0).sum())} rows (column 'support' counts them)" in text


@pytest.mark.parametrize(("table", "args", "needle"), [
    ("a,D,n\n1,0,2\n2,1,-1\n", ["--count", "n"], "line 3, column 'n' (the count): -1 is not a non"),
    ("a,D,n\n1,0,2\n2,1,x\n", ["--count", "n"], "line 3, column 'n' (the count): 'x' is not a non"),
    ("a,D,n\n1,0,2\n2,1,\n", ["--count", "n"], "line 3, column 'n' (the count): missing value"),
    ("a,D,n\n1,0,2\n2,1,2.5\n", ["--count", "n"], "line 3, column 'n' (the count): 2.5 is not a"),
    ("a,D,n\n1,0,0\n2,1,0\n", ["--count", "n"], "every row has count 0"),
    ("a,D,n\n1,0,1\n", ["--count", "m"], "count column 'm' not found"),
    ("a,D,n\n1,0,1\n", ["--count", "D"], "cannot be both the count and the decision"),
    ("a,D,n\n1,0,1\n", ["--count", "n", "-c", "a,n"], "cannot be both the count and a condition"),
])
def test_bad_counts(tmp_path, capsys, table, args, needle):
    p = tmp_path / "t.csv"
    p.write_text(table)
    code, out, err = run(["reduce", str(p), "-d", "D", *args], capsys)
    assert code == 2 and out == "" and needle in err and err.count("\n") == 1, err


def test_the_rules_learn_table_shape(tmp_path, capsys):
    """A table as `roughnav rules learn` writes it: actions 0..4 or none, a support per row."""
    p = tmp_path / "table.csv"
    p.write_text("Disgoal,Disleft,Disright,Disahead,D,support\n0,1,1,0,0,5\n0,1,1,0,none,2\n"
                 "0,2,1,0,1,3\n1,1,2,0,2,0\n")
    code, out, _ = run(["reduce", str(p), "-d", "D", "--count", "support", "--json"], capsys)
    obj = json.loads(out)
    assert code == 0 and obj["objects"] == 10 and obj["conditions"] == [
        "Disgoal", "Disleft", "Disright", "Disahead"]
    assert obj["reduced_table"] == [{"Disleft": 1, "D": "0", "count": 5},
                                    {"Disleft": 2, "D": "1", "count": 3},
                                    {"Disleft": 1, "D": "none", "count": 2}]
    assert [r["support"] for r in obj["rules"]] == [7, 3]


def test_the_readme_commands_parse():
    """Every `roughnav reduce/discretize` line of README's engine section names options the
    command knows, with values it takes (parsed, not run: the files are examples)."""
    import shlex
    from pathlib import Path

    from roughnav.cli import _register, cli

    _register()
    readme = (Path(__file__).parents[2] / "README.md").read_text(encoding="utf-8")
    block = readme.split("## The rough-set engine")[1].split("```bash")[1].split("```")[0]
    lines = [ln.split("  #")[0] for ln in block.splitlines() if ln.startswith("roughnav ")]
    assert len(lines) >= 10
    for line in lines:
        name, *args = shlex.split(line)[1:]
        cli.commands[name].make_context(name, args)
