"""The README's picture matches the code: the documented command regenerates it, and the
regenerated GIF shows the same simulation (its trace digest) in the same frames."""

from __future__ import annotations

import shlex
from pathlib import Path

import numpy as np
import pytest
from PIL import Image, ImageSequence

from roughnav.cli import main

ROOT = Path(__file__).parents[2]
GIF = "docs/images/complex.gif"


def _command() -> list[str]:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    assert f"]({GIF})" in readme  # shown
    lines = [ln for ln in readme.splitlines() if ln.startswith(f"roughnav replay {GIF} ")]
    assert len(lines) == 1
    return shlex.split(lines[0])[1:]


def _frames(path: Path) -> list[np.ndarray]:
    return [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(Image.open(path))]


def test_readme_gif_is_what_its_command_makes(tmp_path: Path) -> None:
    args = _command()
    args[1] = str(tmp_path / "regenerated.gif")
    with pytest.raises(SystemExit) as ex:
        main(args)
    assert ex.value.code in (0, None)
    old, new = ROOT / GIF, tmp_path / "regenerated.gif"
    assert Image.open(old).info["comment"] == Image.open(new).info["comment"]  # the same trace
    a, b = _frames(old), _frames(new)
    assert len(a) == len(b)
    # the same pictures (a different matplotlib or FreeType may move an edge pixel or two)
    for fa, fb in zip(a, b, strict=True):
        assert fa.shape == fb.shape
        assert (np.abs(fa.astype(int) - fb.astype(int)).sum(axis=2) > 0).mean() < 0.01
    assert old.stat().st_size < 1_000_000  # small
