"""Replays: exact (every method, checked against the stored runs bit for bit), their frames,
GIF/MP4 and the self-contained web viewer, in headless Chromium where it is installed."""

from __future__ import annotations

import io
import json
import re
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from roughnav.agents.methods import METHODS
from roughnav.agents.qlearning import T_COLLIDED, T_X, T_Y, TRACE_FIELDS
from roughnav.agents.rule_learning import RuleLearningConfig
from roughnav.cli import main
from roughnav.errors import InputError
from roughnav.experiments import replay as rp
from roughnav.experiments.config import ExperimentConfig
from roughnav.experiments.reproduce import reproduce
from roughnav.experiments.runs import load_result
from roughnav.experiments.viewer import HEADLINE_FILE
from roughnav.sim.render import STYLE, render_frames, status_lines
from tests import browser

# every method, the rules of hybrid-learned learned from a small practice, the random walks
SMALL = ExperimentConfig(seeds=1, simple_cycles=4, complex_cycles=6, walk_cycles=2,
                         methods=METHODS, learned_rules=RuleLearningConfig(worlds=3, cycles=10))


@pytest.fixture(scope="module")
def folder(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("replay") / "out"
    reproduce(SMALL, out, workers=1, progress=False)
    return out


@pytest.fixture(scope="module")
def setup(folder: Path) -> rp.Setup:
    return rp.from_folder(folder)


@pytest.mark.parametrize("method", METHODS)
def test_replay_reproduces_every_stored_run_bit_for_bit(setup: rp.Setup, method: str) -> None:
    starts = ["scratch", "transfer"] + (["walk"] if method != "random" else [])
    for world, start in [("simple", "scratch")] + [("complex", s) for s in starts]:
        spec = rp.spec_for(setup, world, start, method, 0)
        done = rp.replay(setup, spec, tuple(range(spec.cycles)))
        assert done.checked, (spec.key, done.note)
        assert sorted(done.result.traces) == list(range(spec.cycles))
        m = done.result.metrics
        for c, tr in done.result.traces.items():
            assert tr.shape == (m.steps[c] + 1, len(TRACE_FIELDS))
            assert int(tr[:-1, T_COLLIDED].sum()) == m.collisions[c]
            # the trace's poses are the stored path's
            stored = done.result.trajectories.get(c)
            if stored is not None:
                assert np.array_equal(tr[:, [T_X, T_Y]], stored)


def test_a_difference_is_named(setup: rp.Setup, folder: Path) -> None:
    spec = rp.spec_for(setup, "complex", "scratch", "hybrid", 0)
    stored = load_result(folder / spec.relpath(), spec)
    done = rp.replay(setup, spec, (0,))
    assert rp.differences(stored, done.result) == []
    steps = stored.metrics.steps.copy()
    steps[-1] += 1
    q = stored.q_table.copy()
    q[0, 0] = np.nextafter(q[0, 0], 1.0)  # one ulp
    bad = stored.__class__(stored.spec, q, stored.metrics._replace(steps=steps),
                           stored.trajectories, stored.collision_table, stored.visit_table,
                           stored.audit)
    assert rp.differences(bad, done.result) == ["metric steps", "q_table"]


def test_folder_checks(tmp_path: Path, folder: Path) -> None:
    with pytest.raises(Exception, match="not a roughnav reproduce folder"):
        rp.from_folder(tmp_path)
    other = tmp_path / "other"
    shutil.copytree(folder, other)
    cfg = json.loads((other / "config.json").read_text())
    cfg["config"]["learner"]["alpha"] = 0.25  # an edited record: the runs' files say otherwise
    (other / "config.json").write_text(json.dumps(cfg))
    edited = rp.from_folder(other)
    with pytest.raises(InputError, match="another configuration"):
        rp.replay(edited, rp.spec_for(edited, "simple", "scratch", "oracle", 0), (0,))


def test_frames_show_the_collision_and_the_verdicts(setup: rp.Setup) -> None:
    spec = rp.spec_for(setup, "complex", "scratch", "qlearning", 0)
    done = rp.replay(setup, spec, tuple(range(spec.cycles)))
    c = next(c for c, tr in done.result.traces.items() if tr[:, T_COLLIDED].any())
    tr = done.result.traces[c]
    states = rp.frame_states(tr, c, "qlearning")
    k = int(np.flatnonzero(tr[:, T_COLLIDED])[0]) + 1  # the frame after the hit
    assert states[k].collided and not states[k - 1].collided
    assert "COLLISION" in "\n".join(status_lines(states[k]))
    frames = render_frames(setup.ctx.worlds["complex"], setup.ctx.sim, states[k - 1: k + 1])
    rim = np.array([int(STYLE["collision"][i: i + 2], 16) for i in (1, 3, 5)])
    hits = [int((np.abs(f.astype(int) - rim).sum(axis=2) < 30).sum()) for f in frames]
    assert hits[0] == 0 and hits[1] > 20  # the rim appears at the collision only


def _cli(capsys, *args: str) -> tuple[int, str]:
    """``roughnav ARGS`` as the command line runs it: (exit status, stdout + stderr)."""
    with pytest.raises(SystemExit) as ex:
        main(list(args))
    out, err = capsys.readouterr()
    return int(ex.value.code or 0), out + err


def test_cli_gif_and_errors(folder: Path, tmp_path: Path, capsys) -> None:
    gif = tmp_path / "r.gif"
    code, out = _cli(capsys, "replay", str(gif), "--from", str(folder), "--method", "oracle",
                     "--compare", "hybrid", "--cycle", "1,last")
    assert code == 0, out
    assert "bit for bit" in out
    im = Image.open(gif)
    assert im.format == "GIF" and im.n_frames > 2 and im.size[0] > im.size[1]  # side by side
    for args, text in [(["x.png"], "must end in"), (["x.gif", "--cycle", "0"], "cycle '0'"),
                       (["x.gif", "--cycle", "7"], "cycle '7'"),
                       (["x.gif", "--world", "simple", "--start", "transfer"], "no 'transfer'")]:
        code, out = _cli(capsys, "replay", str(tmp_path / args[0]), "--from", str(folder),
                         *args[1:])
        assert code == 2 and text in out and len(out.strip().splitlines()) == 1, out
    code, out = _cli(capsys, "replay", str(tmp_path / "y.gif"), "--from", str(tmp_path))
    assert code == 2 and "not a roughnav reproduce folder" in out, out
    assert not (tmp_path / "x.gif").exists() and not (tmp_path / "y.gif").exists()


def test_cli_mp4(folder: Path, tmp_path: Path, capsys) -> None:
    pytest.importorskip("imageio_ffmpeg", reason="the video extra (imageio-ffmpeg) is not installed")
    mp4 = tmp_path / "r.mp4"
    code, out = _cli(capsys, "replay", str(mp4), "--from", str(folder), "--method", "hybrid",
                     "--cycle", "1")
    assert code == 0, out
    data = mp4.read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000


def test_viewer_is_self_contained(folder: Path) -> None:
    page = (folder / HEADLINE_FILE).read_text(encoding="utf-8")
    assert HEADLINE_FILE in (folder / "report.md").read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", page)
    assert "fetch(" not in page and "XMLHttpRequest" not in page and "import(" not in page
    blob = re.search(r'<script id="data" type="application/json">(.*?)</script>', page, re.S)
    data = json.loads(blob.group(1))
    assert [p["method"] for p in data["panels"]] == ["hybrid-learned", "qlearning"]
    assert all(p["checked"] for p in data["panels"])
    assert [c["cycle"] for c in data["panels"][0]["cycles"]] == [1, 3, 6]


@pytest.mark.skipif(browser.missing() is not None, reason=str(browser.missing()))
def test_viewer_in_headless_chromium(folder: Path, setup: rp.Setup, tmp_path: Path) -> None:
    """No console error; after a scripted scrub, the screenshot shows the robot at the pose the
    stored run file recorded for that step."""
    page = folder / HEADLINE_FILE
    data = json.loads(re.search(r'<script id="data" type="application/json">(.*?)</script>',
                                page.read_text(encoding="utf-8"), re.S).group(1))
    spec = rp.spec_for(setup, "complex", "transfer", "hybrid-learned", 0)
    stored = load_result(folder / spec.relpath(), spec).trajectories[spec.cycles - 1]
    last = len(data["panels"][0]["cycles"]) - 1
    k = len(stored) - 1  # the last step: the robot is at the goal, far from the start
    with browser.chromium() as d:
        browser.open_page(d, page)
        d.execute_script(f"""
            const sel = document.getElementById("cycle"); sel.value = "{last}";
            sel.dispatchEvent(new Event("change"));
            const s = document.getElementById("scrub"); s.value = {k};
            s.dispatchEvent(new Event("input"));""")
        assert d.execute_script("return document.getElementById('scrub').value") == str(k)
        at, start = (d.execute_script(f"return window.roughnav.toPage(0, {x}, {y})")
                     for x, y in (stored[k], stored[0]))
        shot = np.asarray(Image.open(io.BytesIO(d.get_screenshot_as_png())).convert("RGB"))
        errors = browser.console_errors(d)
    assert errors == []
    robot = np.array([int(STYLE["robot"][i: i + 2], 16) for i in (1, 3, 5)])

    def near_robot_colour(p: list[float]) -> bool:  # most of the body around the centre
        x, y = round(p[0]), round(p[1])  # (the heading line crosses it)
        patch = shot[y - 4: y + 5, x - 4: x + 5].astype(int)
        return bool((np.abs(patch - robot).sum(axis=2) < 40).mean() > 0.7)

    assert near_robot_colour(at)  # the robot is drawn where the stored run put it
    assert not near_robot_colour(start)  # and not where it started


def test_run_files_of_format_3_are_still_read(folder: Path, setup: rp.Setup,
                                              tmp_path: Path) -> None:
    """A run file written before the clearance was measured: read, its clearance NaN, and a
    replay still checks everything else."""
    spec = rp.spec_for(setup, "simple", "scratch", "qlearning", 0)
    with np.load(folder / spec.relpath(), allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files if k != "m_min_clearance"}
    arrays["format"] = np.array(3)
    old = tmp_path / "old.npz"
    np.savez_compressed(old, **arrays)
    r = load_result(old, spec)
    assert np.isnan(r.metrics.min_clearance).all()
    done = rp.replay(setup, spec, (0,))
    assert rp.differences(r, done.result) == []
    assert (done.result.metrics.min_clearance >= 0).all()


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.booleans(), st.integers(0, 500)), min_size=1, max_size=30),
       st.integers(1, 200))
def test_spl_properties(cycles: list[tuple[bool, int]], shortest: int) -> None:
    from roughnav.agents.qlearning import CycleMetrics
    from roughnav.experiments.navigation import cycle_metrics

    m = CycleMetrics.zeros(len(cycles))
    m.reached[:] = [r for r, _ in cycles]
    m.steps[:] = [s for _, s in cycles]
    nav = cycle_metrics(m, shortest)
    spl = nav["spl"]
    assert ((spl >= 0) & (spl <= 1)).all()
    assert (spl[~m.reached] == 0).all()  # a time-out scores nothing
    assert (nav["timeout"] == ~m.reached).all()
    exact = m.reached & (m.steps == shortest)
    assert (spl[exact] == 1).all()  # the shortest path itself scores 1
    longer = m.reached & (m.steps > shortest)
    assert np.allclose(spl[longer], shortest / m.steps[longer])
    assert np.isnan(cycle_metrics(m, -1)["spl"]).all()  # no shortest path known


def test_the_rules_that_fired_are_the_rule_sets_own(setup: rp.Setup) -> None:
    """The viewer's reasons (read from the controller's bitmaps) are the rules RuleSet.matching
    finds in each traced state, and they forbid exactly what the controller's rule bits say."""
    from roughnav.agents.qlearning import T_FORBID, T_LAST, T_LEVELS, T_SONAR
    from roughnav.sim.sonar_shield import state_labels

    sh = setup.ctx.shields["hybrid-learned"]
    d_r = setup.ctx.sim.d_r
    levels = list(sh.sonar.edges_for(d_r))  # the levels the rules' labels make
    spec = rp.spec_for(setup, "complex", "scratch", "hybrid-learned", 0)
    done = rp.replay(setup, spec, tuple(range(spec.cycles)))
    rows = 0
    for tr in done.result.traces.values():
        for row in tr:
            got = setup.explain["hybrid-learned"](row)
            fired = sh.sonar.rules.matching(state_labels(
                row[T_SONAR: T_SONAR + 9], int(row[T_LEVELS + 3]), int(row[T_LAST]), levels, d_r))
            for a in range(5):
                want = sorted(r.describe("forbid", "generalized") for r in fired
                              if a in r.decisions)
                rules_here = sorted(w.removesuffix(" (overridden: the move was found free here)")
                                    for w in got[a] if not w.startswith("online memory"))
                assert rules_here == want
                if not sh.online:
                    assert bool(want) == bool((int(row[T_FORBID]) >> a) & 1)
            rows += 1
    assert rows > 10
