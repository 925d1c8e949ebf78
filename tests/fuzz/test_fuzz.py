"""Every user-file loader survives garbled input with the project's own one-line error."""

import pytest
from hypothesis import HealthCheck, given, settings

from tests.fuzz.targets import TARGETS, check_one


@pytest.mark.parametrize("name", list(TARGETS))
def test_loader_never_raises_anything_else(name, tmp_path_factory):
    strategy, loader, filename = TARGETS[name]
    folder = tmp_path_factory.mktemp("fuzz")

    @settings(max_examples=150, suppress_health_check=list(HealthCheck))
    @given(strategy())
    def run(data):
        check_one(loader, folder / filename, data)

    run()


CLI = {
    "decision-table CSV": lambda f, out: ["reduce", str(f), "--decision", "D", "--out", str(out)],
    "world file (YAML)": lambda f, out: ["world", "show", str(f), "--out", str(out)],
}


@pytest.mark.parametrize("name", list(CLI))
def test_cli_exits_2_with_one_line_and_writes_nothing(name, tmp_path_factory, capsys):
    from roughnav.cli import main

    strategy, _, filename = TARGETS[name]
    folder = tmp_path_factory.mktemp("cli")

    @settings(max_examples=40, suppress_health_check=list(HealthCheck))
    @given(strategy())
    def run(data):
        path, out = folder / filename, folder / "out.file"
        path.write_bytes(data)
        if out.exists():
            out.unlink()
        with pytest.raises(SystemExit) as exc:
            main(CLI[name](path, out))
        err = capsys.readouterr().err
        if exc.value.code == 0:
            return
        assert exc.value.code == 2, err
        assert err.startswith("roughnav: error: ") and err.count("\n") == 1, err
        assert not out.exists()
        assert not [p for p in folder.iterdir() if p.name.startswith(".out")]  # no temp left

    run()
