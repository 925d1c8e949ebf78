"""The data sets of benchmarks/bench_classify.py: made from their published definitions, shipped
in scikit-learn, or read from UCI files the user supplies (never stored in this repository).

* MONK's problems (Thrun et al. 1991, "The MONK's problems: a performance comparison of different
  learning algorithms", CMU-CS-91-197): six attributes with 3, 3, 2, 3, 4, 2 values (1-based), all
  432 combinations, the three concepts below. The official test sets are all 432 examples; the
  official training sets (124, 169, 122 examples) are particular samples, and MONK-3's has 5%
  of its labels flipped. They are read from ``monks-N.train`` in the data folder when present;
  otherwise a documented stand-in is drawn: as many examples, without replacement, from
  ``numpy.random.default_rng(seed)``, and for MONK-3 the labels of 6 of them (5% of 122) flipped.
* Tic-tac-toe endgame (UCI): every board at the end of a legal game (x moves first; a game ends
  when a player has three in a row or the board is full), 958 boards, "positive" when x has won.
* iris, wine, breast_cancer: shipped with scikit-learn.
* car, zoo, voting (house-votes-84), mushroom (agaricus-lepiota): real UCI files, read from
  ``--data-dir`` when given. Car evaluation cannot be made here: its concept hierarchy (Bohanec &
  Rajkovič 1988) is published, but not the tables of its intermediate concepts.

Data sets the classifier's defaults were never chosen on (the benchmark's "unseen" group, a check
that a default chosen on the others does not overfit them):

* balance-scale (UCI; Siegler 1976): all 625 combinations of left weight, left distance, right
  weight, right distance in 1..5; "L" when left weight × distance is larger, "R" when smaller, "B"
  when equal.
* LED-7 (UCI "LED display domain", Breiman et al. 1984, the generator's definition): a digit
  0..9 drawn uniformly, its seven segments, each inverted with probability 0.1; 500 rows drawn
  from a fixed seed.
* digits (scikit-learn's 8×8 handwritten digits): 64 pixel counts 0..16, continuous to the
  classifier (more than ``max_labels`` values).
* synthetic: scikit-learn's ``make_classification`` (1,000 rows, 10 features of which 5
  informative, 3 classes, fixed seed), once on its raw features ("synthetic-num") and once cut
  into quartiles of the whole column, as labels q1..q4 ("synthetic-cat").
* Data sets shipped with every R installation (packages datasets and MASS), exported by
  ``Rscript`` when it is on PATH (no network): titanic (``datasets::Titanic``, its 2,201
  passengers: class, sex, age → survived), biopsy (``MASS::biopsy``, UCI's original Wisconsin
  breast cancer: nine 1..10 scores, 16 missing, → benign/malignant), glass (``MASS::fgl``, UCI
  glass identification: nine measurements → six types) and pima (``MASS::Pima.tr`` and
  ``Pima.te``, UCI's Pima diabetes without missing values: seven measurements → diabetic).

UCI files are read as published (comma separated, no header; MONK's space separated with an id),
or with a header line, or MONK's in ARFF form; every value is a label ("?" included).
"""

from __future__ import annotations

import csv
import io
import itertools
import shutil
import subprocess
from pathlib import Path
from typing import NamedTuple

import numpy as np

MONK_VALUES = (3, 3, 2, 3, 4, 2)
MONK_TRAIN_SIZES = {1: 124, 2: 169, 3: 122}


class Data(NamedTuple):
    name: str
    x: np.ndarray  # (n, m) labels (object) or floats
    y: np.ndarray  # (n,) labels
    names: list[str]


def monk_examples() -> np.ndarray:
    """All 432 attribute combinations, in the official test files' order."""
    return np.array(list(itertools.product(*(range(1, k + 1) for k in MONK_VALUES))))


def monk_class(problem: int, x: np.ndarray) -> np.ndarray:
    """The three target concepts (1 = member)."""
    a1, a2, _, a4, a5, _ = x.T
    if problem == 1:  # (a1 = a2) or (a5 = 1)
        y = (a1 == a2) | (a5 == 1)
    elif problem == 2:  # exactly two of the six attributes have their first value
        y = (x == 1).sum(axis=1) == 2
    elif problem == 3:  # (a5 = 3 and a4 = 1) or (a5 ≠ 4 and a2 ≠ 3)
        y = ((a5 == 3) & (a4 == 1)) | ((a5 != 4) & (a2 != 3))
    else:
        raise ValueError(problem)
    return y.astype(np.int64)


def _read_monk_file(path: Path) -> tuple[np.ndarray, np.ndarray]:
    rows = []
    data = not path.read_text().lstrip().startswith("@")
    for line in path.read_text().splitlines():
        line = line.strip()
        if not line or line.startswith("%"):
            continue
        if not data:
            data = line.lower() == "@data"
            continue
        fields = line.replace(",", " ").split()
        rows.append([int(v) for v in fields[:7]])
    arr = np.array(rows)
    return arr[:, 1:], arr[:, 0]


def monk(problem: int, data_dir: Path | None, seed: int = 0) -> tuple[Data, Data, str]:
    """(train, test, where the training set came from)."""
    x = monk_examples()
    names = [f"a{i}" for i in range(1, 7)]
    test = Data(f"MONK-{problem}", x, monk_class(problem, x), names)
    f = None if data_dir is None else data_dir / f"monks-{problem}.train"
    if f is not None and f.is_file():
        tx, ty = _read_monk_file(f)
        return Data(test.name, tx, ty, names), test, "official"
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(432, size=MONK_TRAIN_SIZES[problem], replace=False))
    ty = test.y[idx].copy()
    if problem == 3:
        flip = rng.choice(idx.size, size=6, replace=False)
        ty[flip] = 1 - ty[flip]
    return Data(test.name, x[idx], ty, names), test, f"drawn (seed {seed})"


def tic_tac_toe() -> Data:
    """The 958 legal end-of-game boards; class "positive" when x has three in a row."""
    lines = [(0, 1, 2), (3, 4, 5), (6, 7, 8), (0, 3, 6), (1, 4, 7), (2, 5, 8), (0, 4, 8), (2, 4, 6)]

    def won(b: list[str], p: str) -> bool:
        return any(all(b[i] == p for i in ln) for ln in lines)

    ends: dict[tuple[str, ...], str] = {}

    def play(b: list[str], p: str) -> None:
        if won(b, "x") or won(b, "o") or "b" not in b:
            ends[tuple(b)] = "positive" if won(b, "x") else "negative"
            return
        for i in range(9):
            if b[i] == "b":
                b[i] = p
                play(b, "o" if p == "x" else "x")
                b[i] = "b"

    play(["b"] * 9, "x")
    boards = sorted(ends)
    names = ["top-left", "top-middle", "top-right", "middle-left", "middle-middle",
             "middle-right", "bottom-left", "bottom-middle", "bottom-right"]
    return Data("tic-tac-toe", np.array(boards, dtype=object),
                np.array([ends[b] for b in boards], dtype=object), names)


def sklearn_data(name: str) -> Data:
    from sklearn import datasets

    d = getattr(datasets, f"load_{name}")()
    return Data(name, np.asarray(d.data, dtype=np.float64), np.asarray(d.target),
                [str(f) for f in d.feature_names])


# the UCI files: (file, number of fields, class field, fields to drop, the class labels)
UCI = {
    "car": ("car.data", 7, 6, (), {"unacc", "acc", "good", "vgood"}),
    "zoo": ("zoo.data", 18, 17, (0,), {"1", "2", "3", "4", "5", "6", "7"}),
    "voting": ("house-votes-84.data", 17, 0, (), {"democrat", "republican"}),
    "mushroom": ("agaricus-lepiota.data", 23, 0, (), {"e", "p"}),
}


def uci(name: str, data_dir: Path | None) -> Data | None:
    """A UCI file from the data folder, or None when it is not there."""
    fname, width, klass, drop, labels = UCI[name]
    if data_dir is None or not (data_dir / fname).is_file():
        return None
    rows = []
    header = None
    for line in (data_dir / fname).read_text().splitlines():
        fields = [f.strip() for f in line.split(",")]
        if len(fields) != width:
            continue
        if not rows and header is None and fields[klass] not in labels:
            header = fields
            continue
        rows.append(fields)
    arr = np.array(rows, dtype=object)
    keep = [j for j in range(width) if j != klass and j not in drop]
    names = [header[j] if header else f"a{j}" for j in keep]
    return Data(name, arr[:, keep], arr[:, klass], names)


def balance_scale() -> Data:
    """The 625 balance-scale examples (see the module docstring)."""
    x = np.array(list(itertools.product(range(1, 6), repeat=4)))
    left, right = x[:, 0] * x[:, 1], x[:, 2] * x[:, 3]
    y = np.where(left > right, "L", np.where(left < right, "R", "B")).astype(object)
    return Data("balance-scale", x, y, ["left-weight", "left-distance", "right-weight",
                                         "right-distance"])


#: The segments a, b, c, d, e, f, g lit for each digit (the UCI LED domain's table).
LED_SEGMENTS = ("1110111", "0010010", "1011101", "1011011", "0111010", "1101011", "1101111",
                "1010010", "1111111", "1111011")


def led7(n: int = 500, noise: float = 0.1, seed: int = 0) -> Data:
    """``n`` noisy LED-7 examples (see the module docstring)."""
    rng = np.random.default_rng(seed)
    digit = rng.integers(0, 10, size=n)
    lit = np.array([[int(c) for c in s] for s in LED_SEGMENTS])[digit]
    flip = rng.random(lit.shape) < noise
    return Data("LED-7", (lit ^ flip).astype(np.int64), digit, list("abcdefg"))


def digits() -> Data:
    from sklearn.datasets import load_digits

    d = load_digits()
    return Data("digits", np.asarray(d.data, dtype=np.float64), np.asarray(d.target),
                [f"px{j}" for j in range(d.data.shape[1])])


def synthetic(labels: bool) -> Data:
    """make_classification's rows, raw or cut into quartile labels (module docstring)."""
    from sklearn.datasets import make_classification

    x, y = make_classification(n_samples=1000, n_features=10, n_informative=5, n_redundant=2,
                               n_classes=3, random_state=0)
    names = [f"f{j}" for j in range(x.shape[1])]
    if not labels:
        return Data("synthetic-num", x, y, names)
    q = np.quantile(x, [0.25, 0.5, 0.75], axis=0)
    codes = (x[:, None, :] > q[None, :, :]).sum(axis=1) + 1
    return Data("synthetic-cat", np.char.add("q", codes.astype(str)).astype(object), y, names)


#: name -> (R expression of a data frame, its class column, label data?)
R_DATA = {
    "titanic": ("local({d <- as.data.frame(Titanic); d[rep(seq_len(nrow(d)), d$Freq), 1:4]})",
                "Survived", True),
    "biopsy": ("MASS::biopsy[, -1]", "class", True),
    "glass": ("MASS::fgl", "type", False),
    "pima": ("rbind(MASS::Pima.tr, MASS::Pima.te)", "type", False),
}


def r_data(name: str) -> Data | None:
    """A data set of R's own packages (see the module docstring), or None without Rscript."""
    expr, klass, labels = R_DATA[name]
    if shutil.which("Rscript") is None:
        return None
    res = subprocess.run(["Rscript", "-e", f"write.csv({expr}, stdout(), row.names = FALSE)"],
                         capture_output=True, text=True, timeout=120)
    if res.returncode != 0:
        return None
    rows = list(csv.reader(io.StringIO(res.stdout)))
    header, rows = rows[0], [r for r in rows[1:] if r]
    j = header.index(klass)
    names = [h for i, h in enumerate(header) if i != j]
    cells = [[v for i, v in enumerate(r) if i != j] for r in rows]
    if labels:  # R's NA is a missing value
        x = np.array([[None if v == "NA" else v for v in r] for r in cells], dtype=object)
    else:
        x = np.array(cells, dtype=np.float64)
    return Data(name, x, np.array([r[j] for r in rows], dtype=object), names)
