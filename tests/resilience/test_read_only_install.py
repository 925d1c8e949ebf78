"""A read-only install used by an account without a writable home (issue 12, point 1): Docker as
non-root, CI, ``nobody``. Once every command crashed, ``--help`` included: "cannot cache function
'pair_bitmap': no locator available". Now numba's cache (and matplotlib's) go to a private
folder in the temporary directory.

For real: a copy of the package and an empty home, both read-only (a read-only bind mount, or
chmod for a user who is not root: tests/resilience/sandbox.py), no NUMBA_CACHE_DIR or
MPLCONFIGDIR, and the commands run against that copy."""

from __future__ import annotations

import os
import shutil
import sys
from pathlib import Path

from tests.resilience.sandbox import ROOT, read_only, run


def test_a_read_only_install_without_a_writable_home(tmp_path: Path) -> None:
    site, home, tmp = tmp_path / "site", tmp_path / "home", tmp_path / "tmp"
    shutil.copytree(ROOT / "src" / "roughnav", site / "roughnav",
                    ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"))
    home.mkdir()
    tmp.mkdir()
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "HOME": str(home),
           "PYTHONPATH": str(site), "TMPDIR": str(tmp), "MPLBACKEND": "Agg", "LANG": "C.UTF-8"}
    table = site / "roughnav" / "data" / "paper_table1.csv"
    script = "; ".join([
        '"$0" -c "import roughnav; print(roughnav.__file__)"',
        'echo "== help"; "$0" -m roughnav --help >/dev/null || echo "exit $?"',
        f'echo "== reduce"; "$0" -m roughnav reduce {table} --comment "#" >/dev/null || echo "exit $?"',
        f'echo "== world"; "$0" -m roughnav world show simple --out {tmp}/w.png >/dev/null '
        '|| echo "exit $?"',
    ])
    with read_only([site, home], ["sh", "-c", script + " 2>&1", sys.executable]) as cmd:
        res = run(cmd, env=env)
    lines = res.stdout.splitlines()
    assert lines[0] == str(site / "roughnav" / "__init__.py"), res.stdout  # the copy is used
    assert lines[1:] == ["== help", "== reduce", "== world"], res.stdout  # no error, no warning
    assert (tmp / "w.png").is_file()
    # the compiled kernels went to this user's private cache folder, and nowhere else
    caches = list(tmp.glob("roughnav-*/numba/**/*.nbi"))
    assert caches, sorted(p.name for p in tmp.rglob("*"))
    folder = caches[0].parents[1]
    assert oct(folder.stat().st_mode & 0o777) == "0o700"
    assert not list(site.rglob("__pycache__")) and not any(home.iterdir())
