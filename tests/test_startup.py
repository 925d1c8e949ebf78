"""Start-up (issue 10, whole commands): `import roughnav` and `roughnav reduce` load only what they
use — no gymnasium, no pandas, no pyarrow.compute on a small CSV, no scipy.linalg (numba's
BLAS probe: roughnav._numba) — while the Gymnasium ids are
still registered whichever of roughnav and gymnasium is imported first. Each case runs in a
fresh interpreter, since what matters is what a first import does."""

import json
import subprocess
import sys

import pytest


def fresh(code: str) -> str:
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    return res.stdout.strip().splitlines()[-1]


def test_a_reduce_command_loads_no_gymnasium_pandas_or_compute(tmp_path):
    p = tmp_path / "t.csv"
    p.write_text("a,b,d\n1,x,0\n2,y,1\n2,x,1\n")
    code = (
        "import json, sys\n"
        "import roughnav\n"
        "after_import = sorted(m for m in ('gymnasium', 'numba', 'pyarrow') if m in sys.modules)\n"
        "from roughnav.cli import main\n"
        "try:\n"
        f"    main(['reduce', {str(p)!r}, '-d', 'd', '--search', 'greedy', '--json'])\n"
        "except SystemExit as e:\n"
        "    assert e.code == 0\n"
        "print(json.dumps([after_import, sorted(m for m in ('gymnasium', 'pandas', "
        "'pyarrow.compute', 'matplotlib', 'scipy.linalg') if m in sys.modules)]))\n"
    )
    after_import, after_command = json.loads(fresh(code))
    assert after_import == [] and after_command == []


@pytest.mark.parametrize("code", [
    # gymnasium imports roughnav for the id's module part
    'import gymnasium as gym; print(gym.make("roughnav:Nav-complex-v0").spec.id)',
    # roughnav first, then gymnasium: registered as gymnasium loads
    'import roughnav, sys; assert "gymnasium" not in sys.modules; import gymnasium as gym; '
    'print(gym.make("roughnav:Nav-complex-v0").spec.id)',
    # gymnasium first, then roughnav: registered at once (and ids work without the prefix)
    'import gymnasium as gym; import roughnav; print(gym.make("Nav-complex-v0").spec.id)',
    # a library that only asks whether gymnasium is installed does not use the finder up
    'import importlib.util, roughnav; assert importlib.util.find_spec("gymnasium"); '
    'import gymnasium as gym; print(gym.spec("Nav-complex-v0").id)',
])
def test_the_gymnasium_ids_are_registered_in_any_order(code):
    assert fresh(code) == "Nav-complex-v0"


def test_roughnav_help_lists_every_command_without_importing_one():
    code = (
        "import json, sys\n"
        "from roughnav.cli import _SUBCOMMANDS, main\n"
        "try:\n"
        "    main(['--help'])\n"
        "except SystemExit as e:\n"
        "    assert e.code == 0\n"
        "loaded = [m for m in sys.modules if m.startswith('roughnav.cli.') or m in ('numba', "
        "'numpy', 'roughnav.roughsets')]\n"
        "print(json.dumps([loaded, sorted(_SUBCOMMANDS)]))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr[-2000:]
    loaded, names = json.loads(res.stdout.strip().splitlines()[-1])
    assert loaded == []
    listed = res.stdout.split("Commands:")[1].splitlines()[1:-1]
    assert [ln.split()[0] for ln in listed] == names


def test_the_listed_help_is_each_commands_own():
    """`roughnav --help` shortens the help kept in _SUBCOMMANDS: it must be the first paragraph of
    the command's help, so the listing is what click would print from the loaded commands."""
    import click

    from roughnav.cli import _SUBCOMMANDS, _Group, _register, cli

    _register()
    for name, (_, summary) in _SUBCOMMANDS.items():
        own = " ".join(cli.commands[name].help.partition("\n\n")[0].split())
        assert summary == own, name
    for width in (60, 80, 100):
        eager, lazy = click.HelpFormatter(width=width), click.HelpFormatter(width=width)
        click.Group.format_commands(cli, click.Context(cli), eager)  # from the loaded commands
        unloaded = _Group("roughnav")
        unloaded.format_commands(click.Context(unloaded), lazy)
        assert lazy.getvalue() == eager.getvalue() != ""


def test_start_up_steps_pause_cycle_collection_once():
    import gc

    from roughnav.cli import start_up

    assert gc.isenabled()
    try:
        with start_up("a test step"):
            assert not gc.isenabled()
        assert gc.isenabled() and gc.get_freeze_count() > 0
        with start_up("a test step"):  # once per process
            assert gc.isenabled()
        gc.disable()
        with start_up("another test step"):  # a caller's own setting is left alone
            pass
        assert not gc.isenabled()
    finally:
        gc.enable()
        gc.unfreeze()


def test_within_entries_kept_a_tables_entries_are_built_once():
    import numpy as np

    from roughnav.roughsets import DecisionTable
    from roughnav.roughsets.reducts import discernibility as disc

    rng = np.random.default_rng(3)
    t = DecisionTable.from_arrays(rng.integers(0, 3, (40, 5)), rng.integers(0, 2, 40))
    wide = DecisionTable.from_arrays(rng.integers(0, 2, (12, 70)), rng.integers(0, 2, 12))
    with disc.entries_kept():
        bitmap = disc.entry_bitsets(t, "pos")[0]
        assert disc.entry_bitsets(t, "pos")[0] is bitmap
        assert disc.entry_bitsets(t, "gd")[0] is not bitmap  # per method
        words = disc.entry_words(wide, "pos")
        assert disc.entry_words(wide, "pos") is words
        fn = str(disc.discernibility_function(t, "pos"))
    again = disc.entry_bitsets(t, "pos")[0]  # outside the block: built anew, equal
    assert again is not bitmap and np.array_equal(again, bitmap)
    assert np.array_equal(disc.entry_words(wide, "pos"), words)
    assert str(disc.discernibility_function(t, "pos")) == fn
