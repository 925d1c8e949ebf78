"""Discernibility matrices and functions for consistent and inconsistent tables.

Three matrices, selected by name. For objects x, y an entry is ``{a ∈ C : a(x) ≠ a(y)}``, present

``skowron``
    whenever d(x) ≠ d(y). Skowron & Rauszer (1992), "The discernibility matrices and functions in
    information systems". Correct for consistent tables. On inconsistent ones, pairs that C cannot
    discern give empty entries, which are dropped (as R's RoughSets does); the prime implicants then
    preserve only "every pair C discerns", a property with no clear meaning on conflicting data.
``pos`` (default)
    whenever d(x) ≠ d(y) and at least one of x, y lies in POS_C(D). The positive-region, or
    "improved", matrix: Ye Dongyi & Chen Zhaojiong (2002), "A new discernibility matrix and the
    computation of a core", Acta Electronica Sinica 30(7); also Hu Xiaohua & Cercone (1995) for
    the consistent case. Its prime implicants are exactly the attribute sets that preserve POS_C(D)
    minimally. The paper cites an "improved discernibility matrix" by Zhi Tao [12] that we could
    not find; it belongs to this family, so ``pos`` is the default.
``gd``
    whenever ∂_C(x) ≠ ∂_C(y), with ∂ the generalized decision. Skowron (1993); Kryszkiewicz (2001),
    "Comparative study of alternative types of knowledge reduction in inconsistent systems"; the
    matrix of ROSETTA and Rseslib. Its prime implicants preserve ∂ for every object, which is what
    the set-valued "forbidden action" rules need.

All three are computed on labels: ``pos`` is equivalent to the plain matrix for the modified
decision d'(x) = d(x) if x ∈ POS_C(D) else ⊥ (it yields the same distinct entries), and ``gd`` to the
plain matrix for the label ∂_C(x). On a consistent table the three coincide.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np

from roughnav.errors import ConfigError, SearchLimitError
from roughnav.roughsets._compiled import hitting, partition
from roughnav.roughsets.basic.concepts import generalized_decision_ids, positive_region_mask
from roughnav.roughsets.basic.table import DecisionTable

METHODS: dict[str, str] = {
    "pos": "positive-region (improved) matrix, Ye & Chen 2002: preserves POS_C(D)",
    "gd": "generalized-decision matrix, Skowron 1993 / Kryszkiewicz 2001: preserves ∂_C",
    "skowron": "classical matrix, Skowron & Rauszer 1992: correct for consistent tables",
}
DEFAULT_METHOD = "pos"
# Above this many attributes the entries go into a hash set instead of a 2^m bitmap.
BITMAP_MAX_ATTRIBUTES = 22
# Up to this many attributes an entry is one int64 word; beyond, a row of uint64 words.
WORD_MAX_ATTRIBUTES = 63


def check_method(method: str) -> str:
    if method not in METHODS:
        raise ConfigError(
            f"unknown discernibility method {method!r} (choose from: {', '.join(METHODS)})"
        )
    return method


def method_labels(table: DecisionTable, method: str) -> np.ndarray:
    """Per object the label whose plain discernibility matrix is the method's matrix.

    The greedy search uses the same labels: a set B preserves the method's invariant iff the
    partition U/IND(B) is consistent with these labels (for ``pos`` and ``gd``), or keeps every
    conflicting pair C can discern (for ``skowron``).
    """
    check_method(method)
    all_cols = list(range(len(table.conditions)))
    if method == "skowron":
        return np.asarray(table.dcodes, dtype=np.int64)
    if method == "pos":
        pos = positive_region_mask(table, all_cols)
        return np.where(pos, table.dcodes, len(table.dlabels)).astype(np.int64)
    if len(table.dlabels) <= 62:
        masks = partition.decision_masks(
            table.columns_t,
            table.cards,
            np.asarray(table.dcodes, dtype=np.int32),
            len(table.dlabels),
        )
        return np.unique(masks, return_inverse=True)[1].reshape(-1).astype(np.int64)
    gid, _ = generalized_decision_ids(table.codes, table.dcodes, len(table.dlabels), all_cols)
    return gid


def _unique_rows(codes: np.ndarray, lab: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    both = np.concatenate([codes, lab[:, None]], axis=1)
    uniq = np.unique(both, axis=0)
    return np.ascontiguousarray(uniq[:, :-1]), np.ascontiguousarray(uniq[:, -1])


def unique_labelled_rows(table: DecisionTable, method: str) -> tuple[np.ndarray, np.ndarray]:
    """The distinct (condition row, method label) pairs: every entry of the method's matrix is
    the entry of some pair of these rows with different labels."""
    return _unique_rows(np.asarray(table.codes, dtype=np.int64), method_labels(table, method))


PAIRS_PER_SLICE = 1 << 22


class EntriesTimeout(Exception):
    """Building the entries ran past the deadline; ``done`` is the share of pairs read."""

    def __init__(self, done: float) -> None:
        super().__init__(f"{done:.0%} of the object pairs read")
        self.done = done


def _in_slices(
    u: int, deadline: float | None, run: Callable[[int, int], np.ndarray]
) -> list[np.ndarray]:
    """run(lo, hi) over row slices of about PAIRS_PER_SLICE pairs each, watching the deadline."""
    import time

    total = u * (u - 1) // 2
    if total <= PAIRS_PER_SLICE:
        return [run(0, u)]
    out, lo, done = [], 0, 0
    while lo < u:
        hi = min(u, lo + max(1, PAIRS_PER_SLICE // max(1, u - lo)))
        out.append(run(lo, hi))
        done += (hi - lo) * (2 * u - lo - hi - 1) // 2
        lo = hi
        if lo < u and deadline is not None and time.monotonic() > deadline:
            raise EntriesTimeout(done / total)
    return out


_kept: ContextVar[dict[tuple[str, int, str], tuple[DecisionTable, Any]] | None] = ContextVar(
    "kept_entries", default=None
)


@contextlib.contextmanager
def entries_kept() -> Iterator[None]:
    """Within the block, the entries of a table (:func:`entry_bitsets`, :func:`entry_words`) are
    built once per method and the same arrays handed out again (their readers do not write to
    them; read-only arrays would be new types to the compiled kernels): ``roughnav reduce``
    searches the reducts and then prints the discernibility function from one pass over the
    pairs of rows."""
    token = _kept.set({})
    try:
        yield
    finally:
        _kept.reset(token)


def _once(kind: str, table: DecisionTable, method: str, build: Callable[[], Any]) -> Any:
    kept = _kept.get()
    if kept is None:
        return build()
    key = (kind, id(table), method)
    if key not in kept:  # the table is held, so its id names no other table meanwhile
        kept[key] = (table, build())
    return kept[key][1]


def entry_bitsets(
    table: DecisionTable, method: str, deadline: float | None = None
) -> tuple[np.ndarray | None, np.ndarray | None]:
    """The distinct non-empty entries of the matrix over unique object pairs, for up to
    WORD_MAX_ATTRIBUTES attributes (:func:`entry_words` takes any number).

    Returns ``(bitmap, None)`` for up to BITMAP_MAX_ATTRIBUTES attributes (bitmap[mask] is True
    when the entry ``mask`` occurs) or ``(None, masks)`` with the distinct masks as int64.
    Raises :class:`EntriesTimeout` past ``deadline`` (``time.monotonic()``; None: no limit).
    """
    return _once("bitsets", table, method, lambda: _entry_bitsets(table, method, deadline))


def _entry_bitsets(
    table: DecisionTable, method: str, deadline: float | None
) -> tuple[np.ndarray | None, np.ndarray | None]:
    m = len(table.conditions)
    if m > WORD_MAX_ATTRIBUTES:
        raise ValueError(f"entry_bitsets takes at most {WORD_MAX_ATTRIBUTES} attributes")
    xu, lu = unique_labelled_rows(table, method)
    u = xu.shape[0]
    if m <= BITMAP_MAX_ATTRIBUTES:
        parts = _in_slices(u, deadline, lambda lo, hi: partition.pair_bitmap(xu, lu, m, lo, hi))
        bitmap = np.logical_or.reduce(parts) if len(parts) > 1 else parts[0]
        bitmap[0] = False  # pairs C cannot discern (skowron on inconsistent tables) are dropped
        return bitmap, None
    parts = _in_slices(u, deadline, lambda lo, hi: partition.pair_set(xu, lu, m, lo, hi))
    masks = np.unique(np.concatenate(parts)) if len(parts) > 1 else parts[0]
    return None, masks[masks != 0]


def n_words(m: int) -> int:
    return max(1, (m + 63) // 64)


def entry_words(table: DecisionTable, method: str, deadline: float | None = None) -> np.ndarray:
    """The distinct non-empty entries as an (E, ⌈m/64⌉) uint64 array, for any number of
    attributes (bit j of word w = condition attribute 64 w + j). Raises
    :class:`EntriesTimeout` past ``deadline``."""
    return _once("words", table, method, lambda: _entry_words(table, method, deadline))


def _entry_words(table: DecisionTable, method: str, deadline: float | None) -> np.ndarray:
    m = len(table.conditions)
    if m <= WORD_MAX_ATTRIBUTES:
        bitmap, masks = entry_bitsets(table, method, deadline)
        if bitmap is not None:
            masks = np.flatnonzero(bitmap)
        return np.ascontiguousarray(np.asarray(masks, dtype=np.int64).view(np.uint64)[:, None])
    xu, lu = unique_labelled_rows(table, method)
    nw = n_words(m)
    parts = _in_slices(
        xu.shape[0], deadline, lambda lo, hi: partition.pair_words(xu, lu, nw, lo, hi)
    )
    return np.unique(np.concatenate(parts), axis=0) if len(parts) > 1 else parts[0]


def absorb_words(words: np.ndarray) -> np.ndarray:
    """The inclusion-minimal rows (absorption law) of distinct uint64-word bitsets."""
    return hitting.absorb_words(np.ascontiguousarray(words, dtype=np.uint64))


def word_indices(row: np.ndarray) -> list[int]:
    """The set bits of one uint64-word bitset, ascending."""
    bits = np.unpackbits(np.ascontiguousarray(row, dtype="<u8").view(np.uint8), bitorder="little")
    return np.flatnonzero(bits).tolist()


def word_int(row: np.ndarray) -> int:
    """One uint64-word bitset as a Python int (bit j = attribute j)."""
    return int.from_bytes(np.ascontiguousarray(row, dtype="<u8").tobytes(), "little")


def _subset_closure(bitmap: np.ndarray, m: int) -> np.ndarray:
    """closure[S] = some present entry is a subset of S (zeta transform over subsets)."""
    sub = bitmap.copy()
    for i in range(m):
        view = sub.reshape(-1, 2, 1 << i)
        view[:, 1, :] |= view[:, 0, :]
    return sub


def absorb_bitmap(bitmap: np.ndarray, m: int) -> np.ndarray:
    """The inclusion-minimal entries (absorption law) as sorted int masks."""
    closure = _subset_closure(bitmap, m)
    has_proper = np.zeros_like(bitmap)
    for i in range(m):
        hp = has_proper.reshape(-1, 2, 1 << i)
        cl = closure.reshape(-1, 2, 1 << i)
        hp[:, 1, :] |= cl[:, 0, :]
    return np.flatnonzero(bitmap & ~has_proper)


def absorb_masks(masks: np.ndarray) -> list[int]:
    """Inclusion-minimal masks of a list of int bitsets."""
    ms = sorted({int(x) for x in masks}, key=lambda v: (v.bit_count(), v))
    kept: list[int] = []
    for v in ms:
        if not any(k & v == k for k in kept):
            kept.append(v)
    return kept


def minimal_hitting_sets_bitmap(bitmap: np.ndarray, m: int) -> np.ndarray:
    """All minimal attribute sets meeting every present entry (prime implicants of the CNF)."""
    closure = _subset_closure(bitmap, m)
    full = (1 << m) - 1
    idx = np.arange(1 << m, dtype=np.int64)
    hits = ~closure[full ^ idx]  # B meets every entry iff no entry fits in the complement of B
    minimal = hits.copy()
    for i in range(m):
        mv = minimal.reshape(-1, 2, 1 << i)
        hv = hits.reshape(-1, 2, 1 << i)
        mv[:, 1, :] &= ~hv[:, 0, :]
    return np.flatnonzero(minimal)


def minimal_hitting_sets_berge(
    clauses: Sequence[int], *, max_sets: int, deadline: float | None
) -> list[int]:
    """Berge's transversal multiplication with absorption after each clause."""
    import time

    trans = [0]
    for c in sorted(clauses, key=lambda v: (v.bit_count(), v)):
        keep = [t for t in trans if t & c]
        grown: set[int] = set()
        bits = [1 << b for b in range(c.bit_length()) if c >> b & 1]
        for t in trans:
            if not t & c:
                for b in bits:
                    grown.add(t | b)
        fresh = [g for g in grown if not any(k & g == k for k in keep)]
        fresh.sort(key=lambda v: v.bit_count())
        minimal_fresh: list[int] = []
        for g in fresh:
            if not any(f & g == f for f in minimal_fresh):
                minimal_fresh.append(g)
        trans = keep + minimal_fresh
        if len(trans) > max_sets:
            raise SearchLimitError(
                f"more than {max_sets} partial reducts: the exact search is explosive here; "
                "use the greedy search (--search greedy) or raise max_reducts"
            )
        if deadline is not None and time.monotonic() > deadline:
            raise SearchLimitError(
                "the exact reduct search ran past its time limit; use the greedy search "
                "(--search greedy) or raise time_limit"
            )
    return trans


class HittingSets(NamedTuple):
    """Outcome of :func:`minimal_hitting_sets_words`."""

    sets: np.ndarray  # (k, ⌈m/64⌉) uint64: the minimal hitting sets found
    complete: bool  # True: these are all of them
    cut: str | None  # why the search stopped early: "time_limit" or "max_sets"
    nodes: int  # search nodes visited


def _hitting_state(edges: np.ndarray, m: int, depth: int) -> hitting.HittingState:
    n_edges = edges.shape[0]
    we, wv = n_words(n_edges), edges.shape[1]
    edges_of = np.zeros((m, we), dtype=np.uint64)
    for f in range(n_edges):
        for v in word_indices(edges[f]):
            edges_of[v, f >> 6] |= np.uint64(1) << np.uint64(f & 63)
    st = hitting.HittingState(
        edges_of=edges_of,
        edge_verts=np.ascontiguousarray(edges, dtype=np.uint64),
        cand=np.zeros((depth, wv), dtype=np.uint64),
        uncov=np.zeros((depth, we), dtype=np.uint64),
        crit=np.zeros((depth, depth, we), dtype=np.uint64),
        cbits=np.zeros((depth, wv), dtype=np.uint64),
        cpos=np.zeros(depth, dtype=np.int64),
        chosen=np.zeros(depth, dtype=np.int64),
        depth=np.zeros(1, dtype=np.int64),
        out=np.zeros((1024, wv), dtype=np.uint64),
        nout=np.zeros(1, dtype=np.int64),
        nodes=np.zeros(1, dtype=np.int64),
    )
    bits = np.zeros(we * 64, dtype=bool)
    bits[:n_edges] = True
    st.uncov[0] = np.packbits(bits, bitorder="little").view("<u8")
    vbits = np.zeros(wv * 64, dtype=bool)
    vbits[:m] = True
    st.cand[0] = np.packbits(vbits, bitorder="little").view("<u8")
    hitting.mmcs_open_level(st, 0)
    return st


def _deeper(st: hitting.HittingState, depth: int) -> hitting.HittingState:
    """The same search state with room for ``depth`` levels."""
    d0 = st.cand.shape[0]

    def grow(a: np.ndarray) -> np.ndarray:
        shape = (depth, depth, *a.shape[2:]) if a.ndim == 3 else (depth, *a.shape[1:])
        b = np.zeros(shape, dtype=a.dtype)
        if a.ndim == 3:
            b[:d0, :d0] = a
        else:
            b[:d0] = a
        return b

    return st._replace(
        cand=grow(st.cand),
        uncov=grow(st.uncov),
        crit=grow(st.crit),
        cbits=grow(st.cbits),
        cpos=grow(st.cpos),
        chosen=grow(st.chosen),
    )


def minimal_hitting_sets_words(
    edges: np.ndarray, m: int, *, max_sets: int | None = None, deadline: float | None = None
) -> HittingSets:
    """All minimal sets of vertices 0..m-1 meeting every edge (rows of uint64 words), by MMCS.

    Works for any number of vertices. The search runs in compiled slices; between slices it
    stops once more than ``max_sets`` sets are found or the clock passes ``deadline``
    (``time.monotonic()``), returning what it found so far (each a true minimal hitting set).
    """
    import time

    edges = np.ascontiguousarray(edges, dtype=np.uint64)
    wv = n_words(m)
    if edges.shape[0] == 0:
        return HittingSets(np.zeros((1, wv), dtype=np.uint64), True, None, 0)
    # a minimal hitting set has a distinct critical edge per member: depth <= min(m, E)
    limit = min(m, edges.shape[0]) + 2
    st = _hitting_state(edges, m, min(limit, 16))
    found: list[np.ndarray] = []
    n_found = 0
    budget = 1024

    def sets() -> np.ndarray:  # joined once, at the end (joined at every slice, 10^5 sets of
        # 10^5 attributes took longer than the search)
        return np.concatenate(found) if found else np.zeros((0, wv), dtype=np.uint64)

    while True:
        t0 = time.monotonic()
        status = hitting.mmcs_run(st, budget)
        k = int(st.nout[0])
        if k:
            found.append(st.out[:k].copy())
            n_found += k
            st.nout[0] = 0
        nodes = int(st.nodes[0])
        if status == hitting.MMCS_DONE:
            return HittingSets(sets(), True, None, nodes)
        if max_sets is not None and n_found > max_sets:
            return HittingSets(sets(), False, "max_sets", nodes)
        now = time.monotonic()
        if deadline is not None and now > deadline:
            return HittingSets(sets(), False, "time_limit", nodes)
        if status == hitting.MMCS_DEEPER:
            st = _deeper(st, min(limit, 2 * st.cand.shape[0]))
        elif status == hitting.MMCS_BUDGET and now - t0 < 0.02:
            budget = min(budget * 2, 1 << 24)  # keep slices around 10-50 ms


@dataclass(frozen=True)
class DiscernibilityFunction:
    """A CNF over attribute names, absorbed: each clause is a disjunction of attributes."""

    clauses: tuple[frozenset[str], ...]
    attributes: tuple[str, ...]

    def __str__(self) -> str:
        if not self.clauses:
            return "TRUE (nothing to discern)"
        order = {a: i for i, a in enumerate(self.attributes)}
        parts = []
        for c in self.clauses:
            names = sorted(c, key=order.__getitem__)
            parts.append(names[0] if len(names) == 1 else "(" + " ∨ ".join(names) + ")")
        return " ∧ ".join(parts)


def mask_names(mask: int, names: Sequence[str]) -> frozenset[str]:
    return frozenset(names[b] for b in range(len(names)) if mask >> b & 1)


def absorbed_clauses(table: DecisionTable, method: str = DEFAULT_METHOD) -> list[int]:
    """The absorbed discernibility function as int bitsets (bit j = condition attribute j)."""
    check_method(method)
    m = len(table.conditions)
    if m <= BITMAP_MAX_ATTRIBUTES:
        bitmap, _ = entry_bitsets(table, method)
        assert bitmap is not None  # a bitmap up to BITMAP_MAX_ATTRIBUTES
        return [int(v) for v in absorb_bitmap(bitmap, m)]
    return [word_int(r) for r in absorb_words(entry_words(table, method))]


def discernibility_function(
    table: DecisionTable, method: str = DEFAULT_METHOD
) -> DiscernibilityFunction:
    names = table.conditions
    clauses = sorted(absorbed_clauses(table, method), key=lambda v: (v.bit_count(), v))
    return DiscernibilityFunction(tuple(mask_names(c, names) for c in clauses), tuple(names))


def discernibility_matrix(
    table: DecisionTable, method: str = DEFAULT_METHOD, *, max_objects: int = 2000
) -> list[list[frozenset[str] | None]]:
    """The full n × n matrix, by the literal definition of each method (for display and teaching).

    ``None`` marks a pair the method does not require to discern; an empty set marks a required
    pair that no attribute discerns (only ``skowron`` on inconsistent tables has those).
    """
    check_method(method)
    n = table.n_objects
    if n > max_objects:
        raise SearchLimitError(
            f"a full matrix of {n} objects is too large to show (limit {max_objects}); "
            "use discernibility_function()"
        )
    names = table.conditions
    cols = list(range(len(names)))
    d = table.dcodes
    pos = positive_region_mask(table, cols)
    gid, _ = generalized_decision_ids(table.codes, d, len(table.dlabels), cols)
    out: list[list[frozenset[str] | None]] = [[None] * n for _ in range(n)]
    for i in range(n):
        for j in range(n):
            if method == "skowron":
                need = d[i] != d[j]
            elif method == "pos":
                need = d[i] != d[j] and (pos[i] or pos[j])
            else:
                need = gid[i] != gid[j]
            if need:
                out[i][j] = frozenset(
                    names[a] for a in cols if table.codes[i, a] != table.codes[j, a]
                )
    return out
