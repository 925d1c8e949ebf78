"""`roughnav classify TRAIN --test TEST`: the classifier of RoughSetClassifier from the command
line — the same predictions as the estimator on the same cells, its summary, one-line errors."""

import csv

import numpy as np
import pytest

from roughnav.cli import main
from roughnav.roughsets.classify.classifier import ClassifierParams


def run(args, capsys):
    with pytest.raises(SystemExit) as exc:
        main([str(a) for a in args])
    out = capsys.readouterr()
    return exc.value.code, out.out, out.err


def mixed_table(n, seed):
    """Text, an integer code (a label column), a fraction, a many-valued integer (discretised),
    missing cells; the class depends on the first three."""
    rng = np.random.default_rng(seed)
    colour = rng.choice(["red", "green", "blue"], n)
    code = rng.integers(1, 5, n)
    size = rng.normal(5.0, 2.0, n).round(2)
    count = rng.integers(0, 500, n)
    cls = np.where((colour == "red") & (size > 5), "big-red",
                   np.where(code > 2, "high", "low"))
    flip = rng.random(n) < 0.1
    cls[flip] = rng.choice(["big-red", "high", "low"], int(flip.sum()))
    rows = []
    for i in range(n):
        cells = [colour[i], str(code[i]), f"{size[i]:g}", str(count[i]), cls[i]]
        if rng.random() < 0.05:
            cells[int(rng.integers(0, 4))] = ""
        rows.append(",".join(cells))
    return "colour,code,size,count,class\n" + "\n".join(rows) + "\n"


def write_split(tmp_path, text):
    head, *rows = text.splitlines()
    train, test = tmp_path / "train.csv", tmp_path / "test.csv"
    train.write_text("\n".join([head, *rows[::2]]) + "\n")
    test.write_text("\n".join([head, *rows[1::2]]) + "\n")
    return train, test


@pytest.mark.parametrize("seed", [0, 1])
def test_the_same_predictions_as_the_estimator_on_pandas_cells(tmp_path, capsys, seed):
    pd = pytest.importorskip("pandas")
    pytest.importorskip("sklearn")
    from roughnav.roughsets.classify.sklearn import RoughSetClassifier

    train, test = write_split(tmp_path, mixed_table(240, seed))
    out = tmp_path / "p.csv"
    code, stdout, _ = run(["classify", train, "-d", "class", "--test", test, "--out", out,
                           "--proba", "--quiet"], capsys)
    assert code == 0, stdout
    got = list(csv.DictReader(out.open()))
    tr, te = pd.read_csv(train), pd.read_csv(test)
    y = tr.pop("class")
    clf = RoughSetClassifier().fit(tr, y)
    truth = te.pop("class")
    assert [r["class"] for r in got] == list(clf.predict(te))
    proba = np.asarray([[float(r[f"p({c})"]) for c in clf.classes_] for r in got])
    assert np.allclose(proba, clf.predict_proba(te), atol=1e-5)
    assert (f"chose {clf.chosen_} by cross-validation on the training objects (5 folds, up to 3 "
            "repeats)") in stdout
    right = int((clf.predict(te) == truth).sum())
    assert f"({right}/{len(te)}) against column 'class'" in stdout
    assert "(2 label, 2 discretised)" in stdout  # colour and code are labels, size and count cut


def test_summary_lists_the_candidates_and_readable_rules(tmp_path, capsys):
    train, test = write_split(tmp_path, mixed_table(240, 0))
    code, stdout, _ = run(["classify", train, "--quiet"], capsys)  # decision: the last column
    assert code == 0
    for cand in ("lookup", "lem2", "dynamic", "cn2"):
        assert f"\n    {cand}" in stdout
    assert "colour=red" in stdout and "size " in stdout  # labels and intervals, not codes
    assert "Test" not in stdout
    code, stdout, _ = run(["classify", train, "--inducer", "lem2", "--test", test, "--quiet"],
                          capsys)
    assert code == 0 and "cross-validation" not in stdout and "accuracy" in stdout


def test_options_default_to_the_estimators_parameters():
    from roughnav.cli.classify import classify_cmd

    d = ClassifierParams()
    opts = {p.name: p.default for p in classify_cmd.params}
    assert opts["inducer"] == d.inducer and opts["cv"] == d.cv
    assert opts["cv_repeats"] == d.cv_repeats and opts["discretizer"] == d.discretizer
    assert opts["max_labels"] == d.max_labels and opts["voting"] == d.voting
    assert opts["seed"] == d.random_state and opts["candidates"] == ",".join(d.candidates)


@pytest.mark.parametrize("args, message", [
    (["--test", "{missing}"], "gone.csv: file not found"),
    (["--out", "{out}"], "--out and --proba need --test"),
    (["-d", "nope"], "decision column 'nope' not found"),
    (["--candidates", "lem2,magic"], "candidates must be a non-empty sequence"),
    (["--test", "{short}", "--out", "{out}"], "column 'size' not found"),
    (["--test", "{texty}", "--out", "{out}"], "column 'size' holds labels that are not numbers"),
    (["--cv", "1"], "--cv"),
])
def test_bad_input_is_one_line_and_writes_nothing(tmp_path, capsys, args, message):
    train, _ = write_split(tmp_path, mixed_table(60, 0))
    short = tmp_path / "short.csv"
    short.write_text("colour,code,count\nred,1,3\n")
    texty = tmp_path / "texty.csv"
    texty.write_text("colour,code,size,count\nred,1,big,3\n")
    out = tmp_path / "out.csv"
    subst = {"{missing}": tmp_path / "gone.csv", "{out}": out, "{short}": short, "{texty}": texty}
    args = [str(subst.get(a, a)) for a in args]
    code, _, err = run(["classify", train, *args, "--quiet"], capsys)
    assert code == 2
    assert err.startswith("roughnav: error:") and err.count("\n") == 1
    assert message in err
    assert not out.exists()


def test_a_missing_value_token(tmp_path, capsys):
    train, test = write_split(tmp_path, mixed_table(200, 3))
    lines = test.read_text().splitlines()
    for i, j in ((1, 2), (2, 0)):  # '?' in a column of numbers and in one of labels
        cells = lines[i].split(",")
        cells[j] = "?"
        lines[i] = ",".join(cells)
    test.write_text("\n".join(lines) + "\n")
    code, _, err = run(["classify", train, "--test", test, "--quiet"], capsys)
    assert code == 2 and "column 'size' holds labels" in err and "--na" in err
    code, stdout, _ = run(["classify", train, "--test", test, "--na", "?", "--quiet"], capsys)
    assert code == 0 and "accuracy" in stdout
