"""examples/maskable_ppo.py and the ``roughnav[deep]`` extra.

CI does not install the extra: the tests that train skip without sb3-contrib; the others need no
torch (the script imports it only after parsing its options)."""

from __future__ import annotations

import importlib.util
import json
import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "examples" / "maskable_ppo.py"
DOC = ROOT / "docs" / "deep_rl.md"
# runs the script as a user without the extra would: importing any of these fails
WITHOUT_EXTRA = ("import runpy, sys\n"
                 "for m in ('torch', 'stable_baselines3', 'sb3_contrib'): sys.modules[m] = None\n"
                 "sys.argv = sys.argv[1:]\n"
                 "runpy.run_path(sys.argv[0], run_name='__main__')\n")


def load_script():
    spec = importlib.util.spec_from_file_location("maskable_ppo", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look the module up
    spec.loader.exec_module(module)
    return module


def run_without_extra(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", WITHOUT_EXTRA, str(SCRIPT), *args],
                          capture_output=True, text=True, timeout=120)


def test_help_needs_no_torch() -> None:
    res = run_without_extra("--help")
    assert res.returncode == 0, res.stderr
    assert "MaskablePPO" in res.stdout
    for option in ("--total-timesteps", "--seeds", "--agents", "--ent-coef", "--anneal-lr",
                   "--out"):
        assert option in res.stdout


def test_missing_extra_is_one_line(tmp_path: Path) -> None:
    res = run_without_extra("--out", str(tmp_path / "out"))
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "Traceback" not in res.stderr
    assert "deep-RL extra" in res.stderr and "pip install torch==2.13.0" in res.stderr
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize(("args", "message"), [
    (["--n-envs", "0"], "--n-envs must be >= 1"),
    (["--agents", "dqn"], "invalid choice: 'dqn'"),
    (["--total-timesteps", "100"], "less than one rollout"),
    (["--seeds", "-1"], "--seeds must be >= 0"),
    (["--learning-rate", "fast"], "invalid float value: 'fast'"),
])
def test_bad_options_are_one_line(args: list[str], message: str) -> None:
    res = run_without_extra(*args)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and message in res.stderr, res.stderr


def test_a_switch_is_on_off_and_its_default() -> None:
    script = load_script()
    default = script.Args().anneal_lr
    assert script.parse_args([]).anneal_lr is default
    assert script.parse_args(["--anneal-lr"]).anneal_lr is True
    assert script.parse_args(["--no-anneal-lr"]).anneal_lr is False


def test_deep_extra_pins_a_cpu_torch_and_the_core_needs_none() -> None:
    project = tomllib.loads((ROOT / "pyproject.toml").read_text("utf-8"))["project"]
    deep = project["optional-dependencies"]["deep"]
    assert "torch==2.13.0" in deep
    assert {re.split(r"[<>=]", d)[0] for d in deep} == {"torch", "stable-baselines3", "sb3-contrib"}
    core = " ".join(project["dependencies"])
    assert not any(name in core for name in ("torch", "stable-baselines3", "sb3"))


def test_doc_table_is_the_scripts_defaults() -> None:
    """docs/deep_rl.md's hyperparameter table is compared with the script's Args."""
    rows = dict(re.findall(r"^\| `(\w+)` \| `([^`]*)` \|", DOC.read_text("utf-8"), re.M))
    options = load_script().options()
    assert list(rows) == [name for name, _, _ in options]
    for name, default, _ in options:
        shown = " ".join(map(str, default)) if isinstance(default, tuple) else str(default)
        assert rows[name] == shown, (name, rows[name], shown)


# ---- with the extra ----
def small_run(out: Path) -> list[str]:
    return ["--seeds", "3", "--total-timesteps", "384", "--n-envs", "2", "--n-steps", "64",
            "--batch-size", "64", "--n-epochs", "1", "--eval-every", "256",
            "--eval-episodes", "1", "--out", str(out)]


def test_example_trains_a_few_hundred_steps(tmp_path: Path, capsys) -> None:
    pytest.importorskip("sb3_contrib")
    script = load_script()
    out = tmp_path / "a"
    script.main(small_run(out))
    rows = {r["agent"]: r for r in (json.loads((out / a / "seed3" / "summary.json").read_text())
                                    for a in script.AGENTS)}
    for agent, row in rows.items():
        assert row["timesteps"] == 384
        assert 0 <= row["greedy_success"] <= 1 and row["greedy_steps"] <= 500
        assert row["train_collisions"] >= 0, agent
        for name in ("model.zip", "best_model.zip", "episodes.csv", "curve.csv"):
            assert (out / agent / "seed3" / name).stat().st_size > 0
        # the best checkpoint is one of the curve's evaluations, and is evaluated like the end
        assert row["best_at"] in (256, 384) and 0 <= row["best_greedy_success"] <= 1
    table = (out / "results.md").read_text()
    assert all(f"| {a} | 1 |" in table for a in script.AGENTS)
    assert "wrote" in capsys.readouterr().out

    # same seed, same numbers; a finished folder is not trained again
    script.main(small_run(tmp_path / "b"))
    for agent in script.AGENTS:
        a, b = ({k: v for k, v in json.loads((o / agent / "seed3" / "summary.json").read_text())
                 .items() if k != "wall_s"} for o in (out, tmp_path / "b"))
        assert a == b, agent
    before = (out / "maskable_ppo" / "seed3" / "model.zip").stat().st_mtime_ns
    script.main(small_run(out))
    assert (out / "maskable_ppo" / "seed3" / "model.zip").stat().st_mtime_ns == before


def test_anneal_lr_goes_linearly_to_zero_over_the_budget() -> None:
    """SB3 calls the schedule with the progress remaining: 1 at the start, 0 at the budget."""
    pytest.importorskip("stable_baselines3")
    script = load_script()
    lr = script.parse_args(["--learning-rate", "0.001", "--anneal-lr"])
    schedule = script.learning_rate(lr)
    assert [schedule(p) for p in (1.0, 0.5, 0.0)] == pytest.approx([0.001, 0.0005, 0.0])
    assert script.learning_rate(script.parse_args(["--no-anneal-lr"])) == script.Args().learning_rate


def test_a_folder_of_other_hyperparameters_is_refused(tmp_path: Path, capsys) -> None:
    pytest.importorskip("sb3_contrib")
    script = load_script()
    (tmp_path / "config.json").write_text(json.dumps({"gamma": 0.5}))
    with pytest.raises(SystemExit) as exc:
        script.main(["--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "other hyperparameters" in err and "gamma" in err


def test_last_move_observation_is_the_move_made() -> None:
    """--observation state+move: the env's levels and info["action_taken"] (6 after reset)."""
    import gymnasium as gym

    script = load_script()
    env = script.LastMove(gym.make("roughnav:Nav-complex-v0", shield="paper"))
    plain = gym.make("roughnav:Nav-complex-v0", shield="paper")
    obs, _ = env.reset(seed=0)
    assert obs.tolist() == [*plain.reset(seed=0)[0], 6] and env.observation_space.contains(obs)
    for action in (0, 4, 1, 2, 3, 0, 0, 0):
        obs, _, _, _, info = env.step(action)
        assert obs.tolist() == [*plain.step(action)[0], info["action_taken"]]
        assert env.observation_space.contains(obs)
