"""Bounded resources (issue 12, points 5 and 6; issue 25, item 10): no more workers than runs to
do nor than the cores, with a warning; input files read with a limit whatever they claim to be;
worlds bounded in size and obstacles; output files with the permissions the umask gives."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from roughnav.errors import InputError
from tests.resilience.test_refuse import run as cli


def test_workers_are_capped_at_the_runs_to_do(tmp_path: Path, monkeypatch, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once 344 processes and 11 GB for --workers 1000 --seeds 2, and no run done."""
    from roughnav.experiments import backends

    started: list[int] = []

    def spy(ctx, workers):  # type: ignore[no-untyped-def]
        started.append(workers)
        return backends.SerialBackend(ctx)  # the same numbers, without starting processes

    monkeypatch.setattr(backends, "LocalBackend", spy)
    cores = os.cpu_count() or 1
    code, _, err = cli(["reproduce", "--seeds", "1", "--methods", "qlearning", "--simple-cycles",
                        "3", "--complex-cycles", "3", "--walk-cycles", "0", "--workers", "1000",
                        "--quiet", "--out", str(tmp_path / "out")], capsys)
    assert code == 0, err
    # one seed, one method: simple, complex and transfer; and never more than the cores
    # (issue 25: 1000 once started 240 processes at the defaults)
    assert started == [min(3, cores)] if cores > 1 else started == []
    assert err == (f"roughnav: warning: --workers 1000 is more than the {cores} cores of this "
                   f"machine; {cores} local workers are started\n")


@pytest.mark.parametrize("option", ["--config", "--world"])
def test_an_endless_input_is_refused_at_once(option: str, tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once read to the end: the size check trusted st_size, which is 0 for /dev/zero."""
    what = "configuration file" if option == "--config" else "world file"
    code, _, err = cli(["train", option, "/dev/zero", "--cycles", "1", "--out",
                        str(tmp_path / "o")], capsys)
    assert code == 2
    assert err == f"roughnav: error: /dev/zero: larger than 1 MiB; not a {what}\n"
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("what", ["rule file", "cuts file"])
def test_an_endless_rule_or_cuts_file_is_refused(what: str, tmp_path: Path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    """`predict /dev/zero` once read until the kernel killed it at 22 GB (limits made small here
    so that the test reads little)."""
    from roughnav.roughsets.preprocess import discretize
    from roughnav.roughsets.rules import rulefile as rules

    monkeypatch.setattr(rules, "MAX_RULE_FILE_BYTES", 2**20)
    monkeypatch.setattr(discretize, "MAX_JSON_BYTES", 2**20)
    data = tmp_path / "t.csv"
    data.write_text("a,d\n1,0\n2,1\n")
    args = (["predict", "/dev/zero", str(data)] if what == "rule file"
            else ["reduce", str(data), "-d", "d", "--cuts", "/dev/zero"])
    code, _, err = cli(args, capsys)
    assert code == 2
    assert err == f"roughnav: error: /dev/zero: larger than 1 MiB; not a {what}\n"


def test_a_large_world_file_is_refused_unread(tmp_path: Path, capsys) -> None:  # type: ignore[no-untyped-def]
    """10^5 circles once took 125 s and 1.2 GB in ``world show``."""
    path = tmp_path / "w.yaml"
    lines = ["arena: {width: 100, height: 100}", "start: {x: 1, y: 1, heading: 0}",
             "goal: {x: 99, y: 99, half_size: 0.3}", "circles:"]
    lines += [f"  - {{x: {10 + i % 80}.5, y: {10 + i // 80 % 80}.5, r: 0.1}}"
              for i in range(100_000)]
    path.write_text("\n".join(lines) + "\n")
    code, _, err = cli(["world", "show", str(path)], capsys)
    assert code == 2
    assert err == f"roughnav: error: {path}: larger than 1 MiB; not a world file\n"


def test_a_world_holds_a_bounded_number_of_obstacles() -> None:
    from roughnav.sim.world import MAX_OBSTACLES, World

    data = {"arena": {"width": 100, "height": 100}, "start": {"x": 1, "y": 1, "heading": 0},
            "goal": {"x": 99, "y": 99, "half_size": 0.3},
            "circles": [{"x": 50, "y": 50, "r": 0.1}] * (MAX_OBSTACLES - 9),
            "walls": [{"x1": 20, "y1": 20, "x2": 21, "y2": 21}] * 10}
    with pytest.raises(InputError, match=f"10_001 obstacles; a world holds at most "
                                         f"{MAX_OBSTACLES:_}"):
        World.from_dict(data, source="w.yaml")
    data["walls"] = data["walls"][:9]
    assert len(World.from_dict(data, source="w.yaml").circles) == MAX_OBSTACLES - 9


# ------------------------------------------------------------------------------------------------
# permissions
# ------------------------------------------------------------------------------------------------
@pytest.fixture
def umask():  # type: ignore[no-untyped-def]
    old = os.umask(0o022)
    yield lambda mask: os.umask(mask)
    os.umask(old)


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_outputs_follow_the_umask(tmp_path: Path, umask, capsys) -> None:  # type: ignore[no-untyped-def]
    """Once 0600 for every output file; a 0644 file overwritten became 0600."""
    world = tmp_path / "w.yaml"
    assert cli(["world", "random", "--seed", "1", "--out", str(world)], capsys)[0] == 0
    assert mode(world) == 0o644
    out = tmp_path / "t"
    assert cli(["train", "--method", "qlearning", "--cycles", "2", "--out", str(out)],
               capsys)[0] == 0
    for p in out.iterdir():
        assert mode(p) == 0o644, p
    umask(0o077)
    assert cli(["world", "random", "--seed", "2", "--out", str(tmp_path / "private.yaml")],
               capsys)[0] == 0
    assert mode(tmp_path / "private.yaml") == 0o600


def test_an_overwritten_file_keeps_its_permissions(tmp_path: Path, umask, capsys) -> None:  # type: ignore[no-untyped-def]
    world = tmp_path / "w.yaml"
    world.write_text("old")
    world.chmod(0o644)
    umask(0o077)  # a stricter umask does not take away what the file had
    assert cli(["world", "random", "--seed", "1", "--out", str(world)], capsys)[0] == 0
    assert mode(world) == 0o644 and world.read_text() != "old"
    world.chmod(0o600)  # and a file made private stays private
    umask(0o022)
    assert cli(["world", "random", "--seed", "3", "--out", str(world)], capsys)[0] == 0
    assert mode(world) == 0o600
