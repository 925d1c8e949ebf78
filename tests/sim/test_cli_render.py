"""`roughnav world show/random` and the pictures (trajectory plot, GIF)."""

from __future__ import annotations

import numpy as np
import pytest
from PIL import Image

from roughnav.cli import main
from roughnav.sim.config import SimConfig
from roughnav.sim.fast import FastSim
from roughnav.sim.render import plot_trajectories, save_cycle_gif, save_trajectory_plot
from roughnav.sim.world import load_world


def run(capsys, *argv: str) -> tuple[int, str, str]:
    with pytest.raises(SystemExit) as exc:
        main(list(argv))
    out, err = capsys.readouterr()
    return exc.value.code, out, err


def test_world_show_builtin_and_png(capsys, tmp_path):
    png = tmp_path / "pics" / "complex.png"
    code, out, _ = run(capsys, "world", "show", "complex", "--out", str(png))
    assert code == 0 and "18 circles" in out and "solvable for robot radius 0.2: yes" in out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert Image.open(png).size[0] > 100
    assert [p.name for p in png.parent.iterdir()] == ["complex.png"]  # no temp files left


def test_world_random_yaml_roundtrip_and_seed(capsys, tmp_path):
    out_file = tmp_path / "r.yaml"
    code, _out, _ = run(capsys, "world", "random", "--seed", "7", "--out", str(out_file))
    assert code == 0 and out_file.exists()
    w = load_world(out_file)
    assert w.name == "random-7"
    code, printed, _ = run(capsys, "world", "random", "--seed", "7")
    assert code == 0 and printed == out_file.read_text()
    code, _, _ = run(capsys, "world", "show", str(out_file))
    assert code == 0


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["world", "show", "nosuch"], "no such world file"),
        (["world", "show", "BAD", "--out", "OUT.png"], "circles[0].r: radius must be > 0"),
        (["world", "show", "simple", "--out", "OUT.txt"], "--out: must end in"),
        (["world", "random", "--seed", "1", "--out", "OUT.txt"], "--out: must end in"),
        (["world", "random", "--seed", "x"], "seed"),
    ],
)
def test_cli_errors_exit_2_one_line_nothing_written(capsys, tmp_path, argv, needle):
    bad = tmp_path / "bad.yaml"
    bad.write_text(
        "arena: {width: 5, height: 5}\nstart: {x: 1, y: 1, heading: 0}\n"
        "goal: {x: 4, y: 4, half_size: 0.3}\ncircles: [{x: 3, y: 3, r: -1}]\n"
    )
    out_dir = tmp_path / "out"
    argv = [a.replace("BAD", str(bad)).replace("OUT", str(out_dir / "o")) for a in argv]
    code, _, err = run(capsys, *argv)
    assert code == 2
    assert err.startswith("roughnav: error: ") and err.count("\n") == 1
    assert needle in err
    assert "Traceback" not in err
    assert not out_dir.exists()


def _cycles(n: int = 3) -> tuple:
    w = load_world("simple")
    sim = FastSim(w, SimConfig())
    rng = np.random.default_rng(0)
    paths, poses, sonar = [], [], []
    for _ in range(n):
        sim.reset()
        pts, ps, ss = [sim.pose[:2]], [sim.pose], [sim.sensing.sonar.copy()]
        for _ in range(80):
            _, _, got = sim.step(int(rng.integers(0, 3)))
            pts.append(sim.pose[:2])
            ps.append(sim.pose)
            ss.append(sim.sensing.sonar.copy())
            if got:
                break
        paths.append(np.array(pts))
        poses, sonar = np.array(ps), np.array(ss)
    return w, paths, poses, sonar


def test_trajectory_plot_and_gif(tmp_path):
    w, paths, poses, sonar = _cycles()
    fig = plot_trajectories(w, paths, title="cycles")
    assert len(fig.axes[0].lines) >= len(paths)
    png = tmp_path / "traj.png"
    save_trajectory_plot(w, paths, png, title="t")
    assert png.read_bytes()[:4] == b"\x89PNG"
    gif = tmp_path / "cycle.gif"
    save_cycle_gif(w, poses[:20], gif, sonar=sonar[:20], fps=5)
    im = Image.open(gif)
    # Pillow merges identical consecutive frames (a robot pressed against an obstacle)
    assert im.format == "GIF" and 1 < getattr(im, "n_frames", 1) <= 20


def test_env_frames_show_a_collision_and_the_forced_back_move():
    """A frame after a collision shows the rim and a forced back move: it no longer looks like
    a normal one (issue 24)."""
    import gymnasium as gym

    from roughnav.sim.render import STYLE

    def count(frame, colour):
        rgb = np.array([int(colour[i: i + 2], 16) for i in (1, 3, 5)])
        return int((np.abs(frame.astype(int) - rgb).sum(axis=2) < 30).sum())

    env = gym.make("roughnav:Nav-complex-v0", render_mode="rgb_array")  # no shield
    env.reset(seed=0)
    before = env.render()
    for _ in range(200):
        _, _, done, _, info = env.step(0)
        if info["collision"] or done:
            break
    assert info["collision"] and info["forced"]
    after = env.render()
    assert count(before, STYLE["collision"]) == 0 and count(after, STYLE["collision"]) > 20
    assert not np.array_equal(before, after)
    env.close()
