"""`roughnav classify --method frnn|posnn|frnn-o` and `roughnav reduce --fuzzy quickreduct`: the
estimators' results from files, one-line errors."""

import csv
import json
from pathlib import Path

import numpy as np
import pytest

from roughnav.cli import main
from roughnav.roughsets.fuzzy import quickreduct

IRIS = Path(__file__).resolve().parents[1] / "data" / "iris.csv"


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in args])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def iris_split(tmp_path):
    head, *rows = IRIS.read_text().splitlines()
    train, test = tmp_path / "train.csv", tmp_path / "test.csv"
    train.write_text("\n".join([head, *rows[::2]]) + "\n")
    test.write_text("\n".join([head, *rows[1::2]]) + "\n")
    return train, test, head.split(",")


def cells(path):
    rows = list(csv.reader(path.open()))
    x = np.array([[float(v) for v in r[:-1]] for r in rows[1:]])
    return x, np.array([r[-1] for r in rows[1:]])


@pytest.mark.parametrize("method", ["frnn", "posnn", "frnn-o"])
def test_the_estimators_predictions_from_files(tmp_path, capsys, method):
    pytest.importorskip("sklearn")
    from roughnav.roughsets.fuzzy import FRNNClassifier, FRNNOClassifier, POSNNClassifier

    train, test, header = iris_split(tmp_path)
    out = tmp_path / "p.csv"
    code, stdout, err = run(["classify", train, "-d", header[-1], "--test", test, "--method",
                             method, "--out", out, "--proba", "--quiet"], capsys)
    assert code == 0, err
    assert f"{method} on {train}: 75 objects, 4 attributes (0 label, 4 numeric" in stdout
    assert "accuracy" in stdout
    got = list(csv.DictReader(out.open()))
    est = {"frnn": FRNNClassifier, "posnn": POSNNClassifier, "frnn-o": FRNNOClassifier}[method]()
    xtr, ytr = cells(train)
    xte, _ = cells(test)
    est.fit(xtr, ytr)
    assert [r[header[-1]] for r in got] == est.predict(xte).tolist()
    p = est.predict_proba(xte)
    np.testing.assert_allclose([float(r[f"p({est.classes_[0]})"]) for r in got], p[:, 0],
                               atol=1e-6)


def test_labels_and_numbers_mixed(tmp_path, capsys):
    rng = np.random.default_rng(0)
    colour = rng.choice(["red", "blue"], 80)
    size = rng.normal(size=80) * 50
    cls = np.where(colour == "red", "r", np.where(size > 0, "big", "small"))
    text = "colour,size,class\n" + "".join(f"{c},{s:.3f},{k}\n" for c, s, k in zip(
        colour, size, cls, strict=True))
    p = tmp_path / "m.csv"
    p.write_text(text)
    code, stdout, err = run(["classify", p, "-d", "class", "--test", p, "--method", "frnn",
                             "--quiet"], capsys)
    assert code == 0, err
    assert "(1 label, 1 numeric" in stdout
    assert float(stdout.split("accuracy ")[1].split("%")[0]) > 95


def one_line(code, err):
    assert code == 2 and err.startswith("roughnav: error: ") and err.count("\n") == 1, err


def test_one_line_errors(tmp_path, capsys):
    train, _, header = iris_split(tmp_path)
    d = header[-1]
    code, _, err = run(["classify", train, "-d", d, "--method", "frnn", "--inducer", "lem2"],
                       capsys)
    one_line(code, err)
    assert "--inducer is an option of the rule classifier" in err
    code, _, err = run(["classify", train, "-d", d, "--k", "3"], capsys)
    one_line(code, err)
    assert "--method" in err
    code, _, err = run(["classify", train, "-d", d, "--method", "knn"], capsys)
    one_line(code, err)
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b,d\n1,2,x\n,3,y\n2,5,x\n")
    code, _, err = run(["classify", bad, "-d", "d", "--method", "frnn"], capsys)
    one_line(code, err)
    assert "bad.csv" in err and "missing" in err
    code, _, err = run(["reduce", train, "-d", d, "--fuzzy", "quickreduct", "--discretize", "md"],
                       capsys)
    one_line(code, err)
    assert "--discretize does not go with --fuzzy" in err
    code, _, err = run(["reduce", train, "-d", d, "--measure", "vqrs"], capsys)
    one_line(code, err)
    assert "add --fuzzy" in err
    code, _, err = run(["reduce", train, "-d", d, "--fuzzy", "quickreduct", "--measure", "rfrs"],
                       capsys)
    one_line(code, err)


@pytest.mark.parametrize("measure", ["fuzzy.dependency", "vqrs"])
def test_reduce_fuzzy_is_quickreduct(tmp_path, capsys, measure):
    train, _, header = iris_split(tmp_path)
    code, stdout, err = run(["reduce", train, "-d", header[-1], "--fuzzy", "quickreduct",
                             "--measure", measure, "--json", "--quiet"], capsys)
    assert code == 0, err
    got = json.loads(stdout)
    x, y = cells(train)
    res = quickreduct(x, y, measure, names=header[:-1])
    assert got["reduct"] == res.names and got["measure_all"] == pytest.approx(res.full)
    assert got["reached"] is True and got["objects"] == 75
    code, stdout, err = run(["reduce", train, "-d", header[-1], "--fuzzy", "quickreduct",
                             "--measure", measure, "--quiet"], capsys)
    assert code == 0, err
    assert f"Fuzzy-rough QuickReduct — measure {measure}" in stdout
    assert f"fuzzy reduct ({len(res.names)} of 4)" in stdout
