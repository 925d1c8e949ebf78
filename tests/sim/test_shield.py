"""The shield table built from rules by enumerating the 256 states."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pytest

from roughnav.errors import ConfigError, InputError
from roughnav.sim.shield import Shield, domain_mask, forbidden_table, load_rules
from roughnav.sim.state import flat_index, table_codes, unflatten


class HandRules:
    """A hand-made rule set: left zone near -> no left turns; both sides near -> nothing."""

    def forbidden(self, state: Mapping[str, int]) -> frozenset[int]:
        out: set[int] = set()
        if state["Disleft"] == 1:
            out |= {1, 2}
        if state["Disleft"] == 1 and state["Disright"] == 1:
            out |= {0, 3, 4}
        return frozenset(out)


def test_forbidden_table_from_hand_rules() -> None:
    f = forbidden_table(HandRules())
    assert f.shape == (256, 5) and f.dtype == np.bool_
    for s in range(256):
        c = table_codes(unflatten(s))
        expected = set(HandRules().forbidden(c))
        assert set(np.flatnonzero(f[s])) == expected
    # L = da (level 0) is decision-table code 1 "near"
    s = flat_index([3, 0, 3, 0])
    assert list(np.flatnonzero(f[s])) == [1, 2]
    shield = Shield(f, "hand")
    assert shield.blocked_states == 16  # L = R = da, any F and G
    assert shield.restricted_states == 64


def test_paper_rules_and_table3_build_a_shield() -> None:
    for source in ("paper", "table3"):
        sh = Shield.from_source(source)
        both_near = flat_index([3, 0, 0, 0])
        assert sh.forbidden[both_near].all()  # Disleft = Disright = 1: every action, back move
        nothing_near = flat_index([3, 3, 3, 0])
        assert not sh.forbidden[nothing_near].any()
    # the "values" domain keeps Table 1's rules to states with an obstacle ahead
    sh = Shield.from_source("paper", "values")
    assert not sh.forbidden[flat_index([3, 0, 0, 0])].any()
    assert sh.forbidden[flat_index([0, 0, 0, 0])].all()
    assert Shield.from_source("paper", "rows").restricted_states < sh.restricted_states


def test_domain_mask_on_a_small_table() -> None:
    from roughnav.roughsets import DecisionTable

    table = DecisionTable.from_rows(
        [{"Disleft": 1, "Disahead": 1, "D": 0}, {"Disleft": 2, "Disahead": 2, "D": 1}],
        decision="D")
    rows = domain_mask(table, "rows")
    values = domain_mask(table, "values")
    for s in range(256):
        c = table_codes(unflatten(s))
        assert rows[s] == ((c["Disleft"], c["Disahead"]) in {(1, 1), (2, 2)})
        assert values[s] == (c["Disleft"] in (1, 2) and c["Disahead"] in (1, 2))


def test_user_table_csv_and_rule_json(tmp_path) -> None:
    csv = tmp_path / "mine.csv"
    csv.write_text("Disleft,Disright,D\n1,1,0\n1,2,1\n2,1,3\n", encoding="utf-8")
    rules, table = load_rules(str(csv))
    sh = Shield.from_rules(rules, str(csv), table=table)
    assert sh.forbidden[flat_index([3, 0, 0, 0]), 0]
    js = tmp_path / "mine.json"
    rules.to_json(js)
    sh2 = Shield.from_source(str(js))
    np.testing.assert_array_equal(sh.forbidden, sh2.forbidden)
    with pytest.raises(ConfigError):
        Shield.from_source(str(js), "values")  # a rule file has no table to take a domain from


@pytest.mark.parametrize("content,suffix", [("x,y\n1,2\n", ".csv"), ("Disleft,D\n1,7\n", ".csv"),
                                            ("{not json", ".json"), ("hello", ".txt")])
def test_bad_rule_sources(tmp_path, content, suffix) -> None:
    p = tmp_path / f"bad{suffix}"
    p.write_text(content, encoding="utf-8")
    with pytest.raises(InputError):
        Shield.from_source(str(p))
    with pytest.raises(InputError):
        Shield.from_source(str(tmp_path / "missing.json"))


def test_shield_table_is_validated() -> None:
    with pytest.raises(ConfigError):
        Shield(np.zeros((256, 4), dtype=np.bool_))
    with pytest.raises(ConfigError):
        Shield(np.zeros((256, 5)))


def test_the_shield_needs_neither_the_env_nor_the_kernels() -> None:
    """Turning rules into a table is the neutral roughnav.sim.shield: building one imports
    neither the Gymnasium env nor the simulator's kernels (the rough-set engine is imported to
    induce the rules)."""
    import subprocess
    import sys

    code = ("import sys\n"
            "from roughnav.sim.shield import Shield\n"
            "Shield.from_source('paper')\n"
            "print(sorted(m for m in ('roughnav.sim.env', 'roughnav.sim.kernels', "
            "'roughnav.sim.controller', 'roughnav.agents.qlearning') if m in sys.modules))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout
    assert out.strip() == "[]"
