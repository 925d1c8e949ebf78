"""docs/sim.md is checked, not trusted: its Python examples run, and its tables of defaults (the
simulator's SimConfig, the env's keyword arguments) are compared with the code."""

from __future__ import annotations

import inspect
import math
import re

import pytest

from roughnav.sim.config import SimConfig
from roughnav.sim.env import NavEnv
from roughnav.sim.vector import NavVectorEnv
from tests.docsections import DOCS, section

DOC = DOCS / "sim.md"


def _table(section: str) -> dict[str, str]:
    """First column (a `name`) -> second column, for every row of the section's tables."""
    rows = {}
    for line in section.splitlines():
        m = re.match(r"\| `(\w+)` \| ([^|]+) \|", line)
        if m:
            rows[m.group(1)] = m.group(2).strip()
    return rows


def _numbers(text: str) -> list[float]:
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?", text.replace("−", "-"))]


@pytest.mark.parametrize("block", re.findall(r"```python\n(.*?)```", DOC.read_text("utf-8"),
                                             re.S))
def test_python_examples_run(block: str, tmp_path, monkeypatch) -> None:
    for optional in ("stable_baselines3", "sb3_contrib"):  # not dependencies: skip without them
        if f"from {optional}" in block or f"import {optional}" in block:
            pytest.importorskip(optional)
    monkeypatch.chdir(tmp_path)
    exec(compile(block, str(DOC), "exec"), {})


def test_simconfig_table_is_the_code() -> None:
    rows = _table(section(DOC, "## Parameters: `SimConfig`"))
    defaults = SimConfig()
    assert set(rows) == set(SimConfig.__dataclass_fields__)
    for name, cell in rows.items():
        value = getattr(defaults, name)
        if name == "sonar_angles_deg":
            assert _numbers(cell) == list(value), cell
        elif value is None:
            assert cell.startswith("`None`"), (name, cell)
        elif isinstance(value, str):
            assert cell == f'`"{value}"`', (name, cell)
        else:
            assert math.isclose(_numbers(cell)[0], value), (name, cell)


def test_env_arguments_table_is_the_code() -> None:
    rows = _table(section(DOC, "## The Gymnasium environment"))
    params = inspect.signature(NavEnv).parameters
    for name in ("config", "shield", "on_collision", "back_move", "on_all_forbidden",
                 "retreat_window", "render_mode", "world"):
        default = params[name].default
        cell = rows[name]
        expected = f"`{default!r}`".replace("'", '"')
        assert cell.startswith(expected), (name, cell, expected)


def test_vector_env_arguments_table_is_the_code() -> None:
    rows = _table(section(DOC, "## The vector env"))
    params = inspect.signature(NavVectorEnv).parameters
    assert set(rows) == {"num_envs", "max_episode_steps", "autoreset_mode", "full_info", "copy"}
    for name, cell in rows.items():
        assert cell.startswith(f"`{params[name].default}`"), (name, cell)
