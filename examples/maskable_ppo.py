"""MaskablePPO and PPO on the paper's robot, with the rough-set shield.

The env is ``gym.make("roughnav:Nav-complex-v0", shield="paper")`` with its default dynamics:
the robot behind ``roughnav reproduce``'s report (collision reflex, forced back move, give-way).
Three agents, the same budget of environment steps:

* ``maskable_ppo``: sb3-contrib's MaskablePPO; the shield's allowed set is the action mask
  (``env.unwrapped.action_masks()``), so the policy never proposes a forbidden action;
* ``ppo_shield``: PPO on the same shielded robot, without masks: the env replaces a forbidden
  action by the allowed action nearest in angle (no forbidden action is ever executed), but the
  policy is not told, and its gradient credits the action it sampled, not the one that moved;
* ``ppo``: PPO on the robot without a shield (reflex still on), as tabular Q-learning is the
  baseline of ``roughnav reproduce``: what the rough-set prior knowledge buys.

For each agent and seed: training (collisions and episodes counted from every step's ``info``),
a greedy evaluation every ``eval_every`` steps (the learning curve) and at the end, and a
sampled-policy evaluation at the end. Both evaluations are made of the final policy and of the
best checkpoint: the policy of the best greedy evaluation of the curve (success, then fewer
steps; the first of equals), kept as SB3's ``EvalCallback`` keeps ``best_model.zip``. Output
folder::

    OUT/config.json                         the hyperparameters of this folder
    OUT/<agent>/seed<N>/model.zip           the trained policy (SB3's own format)
    OUT/<agent>/seed<N>/best_model.zip      the best checkpoint of the curve
    OUT/<agent>/seed<N>/episodes.csv        every training episode: end step, steps, return,
                                            collisions, success
    OUT/<agent>/seed<N>/curve.csv           greedy evaluation every eval_every steps
    OUT/<agent>/seed<N>/summary.json        this run's figures (its presence: the run is done)
    OUT/results.csv, OUT/results.md         one row per run; the table per agent over seeds

A finished run is skipped when the same command runs again (a killed job resumes); a folder
made with other hyperparameters is refused.

    pip install torch==2.13.0          # first: a CPU build (else pip pulls GBs of CUDA)
    pip install -e ".[deep]"           # stable-baselines3, sb3-contrib
    python examples/maskable_ppo.py --help
    python examples/maskable_ppo.py --seeds 0 1 2 --out results/deep_rl
"""

from __future__ import annotations

import argparse
import csv
import dataclasses
import io
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated as A
from typing import Any, NoReturn, get_type_hints

import gymnasium as gym
import numpy as np

import roughnav  # noqa: F401  (registers the ids)
from roughnav.sim.config import N_MOVES

AGENTS = ("maskable_ppo", "ppo_shield", "ppo")
OBSERVATIONS = ("state", "state+move")


# ---- hyperparameters (each is the command-line option of the same name) ----
@dataclass(frozen=True)
class Args:
    env_id: A[str, "Gymnasium id; the env's default dynamics"] = "roughnav:Nav-complex-v0"
    shield: A[str, "the shield: paper, table3, a rule JSON or CSV, oracle"] = "paper"
    observation: A[str, "state: the env's levels [F, L, R, G]; state+move: and the move just "
                        "made (LastMove)"] = "state"
    agents: A[tuple[str, ...], f"agents to train, among {', '.join(AGENTS)}"] = AGENTS
    seeds: A[tuple[int, ...], "one run per agent and seed"] = (0, 1, 2)
    total_timesteps: A[int, "environment steps per run, summed over the envs, rounded down to "
                            "whole rollouts"] = 300_000
    n_envs: A[int, "copies of the env, stepped in turn in one process (DummyVecEnv)"] = 8
    n_steps: A[int, "steps per env per rollout (a rollout: n_envs * n_steps)"] = 256
    batch_size: A[int, "minibatch size"] = 256
    n_epochs: A[int, "passes over each rollout"] = 10
    learning_rate: A[float, "Adam step size"] = 3e-4
    anneal_lr: A[bool, "anneal the step size linearly from learning_rate to 0 over the "
                       "budget (CleanRL's anneal_lr)"] = True
    gamma: A[float, "discount"] = 0.99
    gae_lambda: A[float, "GAE lambda"] = 0.95
    clip_range: A[float, "PPO clipping"] = 0.2
    ent_coef: A[float, "entropy bonus"] = 0.0
    vf_coef: A[float, "value loss weight"] = 0.5
    net_arch: A[tuple[int, ...], "hidden layers of the policy and value networks"] = (64, 64)
    eval_every: A[int, "greedy evaluation (one episode) every this many steps"] = 20_000
    eval_episodes: A[int, "episodes of the final evaluation, greedy and sampled"] = 20
    threads: A[int, "torch threads (2 cores, and the envs need one)"] = 1
    out: A[str, "output folder (its finished runs are kept and skipped)"] = "results/deep_rl"


CHOICES = {"agents": AGENTS, "observation": OBSERVATIONS}


def options() -> list[tuple[str, Any, str]]:
    """(name, default, help) of every field of Args."""
    hints = get_type_hints(Args, include_extras=True)
    return [(f.name, f.default, hints[f.name].__metadata__[0]) for f in dataclasses.fields(Args)]


def fail(message: str) -> NoReturn:
    """The one line a user sees for bad input or a missing extra; exit status 2."""
    print(f"maskable_ppo.py: error: {message}", file=sys.stderr)
    sys.exit(2)


class Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, without argparse's usage block
        fail(f"{message} (see --help)")


def parse_args(argv: list[str] | None = None) -> Args:
    parser = Parser(
        description=__doc__.split("\n\n")[0],
        epilog="Needs the deep-RL extra: pip install torch==2.13.0 && pip install -e '.[deep]'.")
    for name, default, help in options():
        flag = f"--{name.replace('_', '-')}"
        if isinstance(default, bool):  # --name / --no-name
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=default,
                                help=f"{help} (default: {default})")
        elif isinstance(default, tuple):
            parser.add_argument(flag, type=type(default[0]), nargs="+", default=default,
                                choices=CHOICES.get(name),
                                help=f"{help} (default: {' '.join(map(str, default))})")
        else:
            parser.add_argument(flag, type=type(default), default=default,
                                choices=CHOICES.get(name), help=f"{help} (default: {default})")
    parsed = vars(parser.parse_args(argv))
    args = Args(**{k: tuple(v) if isinstance(v, list) else v for k, v in parsed.items()})
    for name in ("total_timesteps", "n_envs", "n_steps", "batch_size", "n_epochs", "eval_every",
                 "eval_episodes", "threads"):
        if getattr(args, name) < 1:
            parser.error(f"--{name.replace('_', '-')} must be >= 1 (got {getattr(args, name)})")
    if min(args.seeds) < 0:
        parser.error(f"--seeds must be >= 0 (got {min(args.seeds)})")
    if budget(args) == 0:
        parser.error(f"--total-timesteps {args.total_timesteps} is less than one rollout "
                     f"(n_envs * n_steps = {args.n_envs * args.n_steps})")
    return args


def budget(args: Args) -> int:
    """The training steps: total_timesteps rounded down to whole rollouts."""
    rollout = args.n_envs * args.n_steps
    return args.total_timesteps // rollout * rollout


def import_sb3() -> Any:
    """torch, SB3 and sb3-contrib, or one line and exit status 2 when the extra is missing."""
    try:
        import sb3_contrib
        import stable_baselines3
        import torch
    except ImportError as err:
        fail(f"needs the deep-RL extra ({err.name} is not installed): "
             "pip install torch==2.13.0 && pip install -e '.[deep]'")
    return torch, stable_baselines3, sb3_contrib


# ---- the environment ----
class LastMove(gym.Wrapper):
    """Observation [F, L, R, G, m]: the env's levels and the move just made, 0-5 from
    ``info["action_taken"]`` (6 after reset). The env is deterministic without sensor noise and
    its 256 states alias many places, so a memoryless greedy policy can loop for ever: a move
    into a state where the shield forbids everything, the forced back move to the very same
    pose, the same move again. Knowing the last move lets the policy act otherwise after a back
    move."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.observation_space = gym.spaces.MultiDiscrete([4, 4, 4, 4, N_MOVES + 1])

    def reset(self, **kwargs: Any) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(**kwargs)
        return np.append(obs, N_MOVES), info

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(action)
        return np.append(obs, info["action_taken"]), reward, terminated, truncated, info


def make_env(args: Args, agent: str) -> Any:
    """One env, the env's default dynamics; masks for MaskablePPO, no shield for the baseline."""
    from sb3_contrib.common.wrappers import ActionMasker
    from stable_baselines3.common.monitor import Monitor

    env = gym.make(args.env_id, shield=None if agent == "ppo" else args.shield)
    if args.observation == "state+move":
        env = LastMove(env)
    env = Monitor(env)  # SB3's episode statistics in the training log
    if agent == "maskable_ppo":
        # Gymnasium 1.x wrappers do not forward attributes: reach the env itself
        env = ActionMasker(env, lambda e: e.unwrapped.action_masks())
    return env


def check_env(args: Args) -> None:
    """A wrong --env-id or --shield is one line, before anything is written."""
    from roughnav.errors import RoughnavError

    try:
        gym.make(args.env_id, shield=args.shield).close()
    except (RoughnavError, gym.error.Error) as err:
        fail(f"cannot make {args.env_id} with shield={args.shield!r}: {err}")


# ---- training ----
def learning_rate(args: Args) -> Any:
    """The step size, or SB3's schedule of it: a function of the progress remaining (1 at the
    start of training, 0 at the end of the budget), called before each rollout's update."""
    from stable_baselines3.common.utils import LinearSchedule

    if not args.anneal_lr:
        return args.learning_rate
    return LinearSchedule(start=args.learning_rate, end=0.0, end_fraction=1.0)


def train_one(args: Args, agent: str, seed: int, run_dir: Path, progress: Any) -> dict[str, Any]:
    from sb3_contrib import MaskablePPO
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import DummyVecEnv

    from roughnav.fileio import atomic_path, atomic_write_text

    venv = DummyVecEnv([lambda: make_env(args, agent) for _ in range(args.n_envs)])
    algo = MaskablePPO if agent == "maskable_ppo" else PPO
    model = algo(
        "MlpPolicy", venv, seed=seed, device="cpu", verbose=0,
        n_steps=args.n_steps, batch_size=args.batch_size, n_epochs=args.n_epochs,
        learning_rate=learning_rate(args), gamma=args.gamma, gae_lambda=args.gae_lambda,
        clip_range=args.clip_range, ent_coef=args.ent_coef, vf_coef=args.vf_coef,
        policy_kwargs={"net_arch": list(args.net_arch)})
    eval_env = make_env(args, agent)
    eval_env.reset(seed=seed)  # seeds its stream once (sensor noise, if turned on)

    episodes: list[tuple[int, int, float, int, bool]] = []
    curve: list[dict[str, Any]] = []

    class Record(BaseCallback):
        """Counts every training collision and episode from the infos; evaluates greedily."""

        def __init__(self) -> None:
            super().__init__()
            self.collisions = 0
            self.next_eval = args.eval_every
            self.best: tuple[float, float] | None = None  # (success, -steps) of best_model.zip
            self.best_at = 0

        def _on_step(self) -> bool:
            for info in self.locals["infos"]:
                self.collisions += info["collision"]
                if "episode" in info:  # Monitor: the episode ended at this step
                    episodes.append((self.num_timesteps, info["episode"]["l"],
                                     info["episode"]["r"], info["collisions"],
                                     bool(info["is_success"])))
            if self.num_timesteps >= self.next_eval:
                self.next_eval += args.eval_every
                res = evaluate(model, eval_env, agent, 1, deterministic=True)
                curve.append({"timesteps": self.num_timesteps,
                              "train_collisions": self.collisions, **res})
                score = (res["success"], -res["steps"])
                if self.best is None or score > self.best:
                    self.best, self.best_at = score, self.num_timesteps
                    with atomic_path(run_dir / "best_model.zip") as tmp:
                        model.save(tmp)
            progress(venv.num_envs)
            return True

    record = Record()
    t0 = time.perf_counter()
    model.learn(budget(args), callback=record)  # SB3 would round up to a whole rollout
    wall = time.perf_counter() - t0

    greedy = evaluate(model, eval_env, agent, args.eval_episodes, deterministic=True)
    sampled = evaluate(model, eval_env, agent, args.eval_episodes, deterministic=False)
    best: dict[str, Any] = {}
    if record.best is not None:  # the curve's best checkpoint, evaluated as the final policy
        best_model = algo.load(run_dir / "best_model.zip", device="cpu")
        for mode, deterministic in (("greedy", True), ("sampled", False)):
            res = evaluate(best_model, eval_env, agent, args.eval_episodes, deterministic)
            best.update({f"best_{mode}_{k}": v for k, v in res.items()})
        best["best_at"] = record.best_at
    venv.close()
    eval_env.close()

    with atomic_path(run_dir / "model.zip") as tmp:
        model.save(tmp)
    columns = ["timesteps", "steps", "return", "collisions", "success"]
    atomic_write_text(run_dir / "episodes.csv", to_csv(
        [dict(zip(columns, e, strict=True)) for e in episodes], columns))
    atomic_write_text(run_dir / "curve.csv", to_csv(
        curve, ["timesteps", "train_collisions", "success", "steps", "collisions"]))
    last = episodes[-max(1, len(episodes) // 10):]  # the last tenth of the training episodes
    first_greedy = next((c["timesteps"] for c in curve if c["success"] == 1.0), None)
    return {
        "agent": agent, "seed": seed,
        "timesteps": int(model.num_timesteps),
        "wall_s": round(wall, 1),
        "train_collisions": int(record.collisions),
        "train_episodes": len(episodes),
        "train_success_last10pct": mean(e[4] for e in last),
        "train_steps_last10pct": mean(e[1] for e in last),
        "first_greedy_success_at": first_greedy,
        **{f"greedy_{k}": v for k, v in greedy.items()},
        **{f"sampled_{k}": v for k, v in sampled.items()},
        **best,
        "versions": versions(),
    }


def evaluate(model: Any, env: Any, agent: str, episodes: int, deterministic: bool
             ) -> dict[str, float]:
    """Success rate, steps and collisions per episode of the policy (masked for MaskablePPO).
    Without sensor noise the env is deterministic: greedy episodes are then all the same."""
    successes = steps = collisions = 0
    for _ in range(episodes):
        obs, _ = env.reset()
        done = False
        while not done:
            masks = env.unwrapped.action_masks() if agent == "maskable_ppo" else None
            kwargs = {"action_masks": masks} if masks is not None else {}
            action, _ = model.predict(obs, deterministic=deterministic, **kwargs)
            obs, _, terminated, truncated, info = env.step(int(action))
            done = terminated or truncated
            steps += 1
        successes += bool(info["is_success"])
        collisions += info["collisions"]
    return {"success": successes / episodes, "steps": steps / episodes,
            "collisions": collisions / episodes}


def versions() -> dict[str, str]:
    from importlib.metadata import version

    return {p: version(p) for p in ("roughnav", "torch", "stable-baselines3", "sb3-contrib",
                                    "gymnasium")}


# ---- the table ----
def mean(values: Any) -> float:
    values = [float(v) for v in values]
    return sum(values) / len(values) if values else math.nan


def to_csv(rows: list[dict[str, Any]], fields: list[str]) -> str:
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n", extrasaction="ignore")
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()


COLUMNS = (  # (header, summary key, format)
    ("greedy success", "greedy_success", "{:.0%}"),
    ("sampled success", "sampled_success", "{:.0%}"),
    ("greedy success, best checkpoint", "best_greedy_success", "{:.0%}"),
    ("sampled success, best checkpoint", "best_sampled_success", "{:.0%}"),
    ("training collisions", "train_collisions", "{:,.0f}"),
    ("training episodes", "train_episodes", "{:,.0f}"),
    ("training success, last 10%", "train_success_last10pct", "{:.0%}"),
    ("steps/episode, greedy", "greedy_steps", "{:.0f}"),
    ("steps/episode, sampled", "sampled_steps", "{:.0f}"),
    ("collisions/episode, greedy", "greedy_collisions", "{:.1f}"),
    ("wall time (s)", "wall_s", "{:.0f}"),
)


def table(rows: list[dict[str, Any]], per_run: bool = False) -> str:
    """Markdown: per agent the mean over seeds and [min, max], or (per_run) one row per run."""
    head = ["agent", "seed" if per_run else "seeds", *(c[0] for c in COLUMNS)]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for agent in AGENTS:
        runs = [r for r in rows if r["agent"] == agent]
        groups = [[r] for r in runs] if per_run else [runs] if runs else []
        for group in groups:
            cells = [agent, str(group[0]["seed"] if per_run else len(group))]
            for _, key, fmt in COLUMNS:
                vals = [float(r[key]) for r in group  # (older summaries lack best_*)
                        if not math.isnan(float(r.get(key, math.nan)))]
                if not vals:  # e.g. no training episode ended
                    cells.append("–")
                    continue
                cell = fmt.format(mean(vals))
                if min(vals) != max(vals):
                    cell += f" [{fmt.format(min(vals))}, {fmt.format(max(vals))}]"
                cells.append(cell)
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> None:
    args = parse_args(argv)
    torch, _, _ = import_sb3()
    torch.set_num_threads(args.threads)
    import click

    from roughnav.fileio import atomic_write_json, atomic_write_text

    check_env(args)
    out = Path(args.out)
    config = json.loads(json.dumps({k: v for k, v in dataclasses.asdict(args).items()
                                    if k not in ("agents", "seeds", "out")}))  # as stored
    # (more agents or seeds may join a folder)
    config_file = out / "config.json"
    if config_file.exists():
        old = json.loads(config_file.read_text(encoding="utf-8"))
        diff = sorted(k for k in set(old) | set(config) if old.get(k) != config.get(k))
        if diff:
            fail(f"{out} holds runs with other hyperparameters ({', '.join(diff)}): "
                 "use another --out")
    atomic_write_json(config_file, config)

    todo = [(a, s) for s in args.seeds for a in args.agents]  # a seed of every agent, then the next
    bar = (click.progressbar(length=len(todo) * budget(args), label="env steps",
                             file=sys.stderr, show_eta=True) if sys.stderr.isatty() else None)

    def progress(n: int) -> None:
        if bar is not None:
            bar.update(n)

    rows = []
    for agent, seed in todo:
        run_dir = out / agent / f"seed{seed}"
        done = run_dir / "summary.json"
        if done.exists():
            summary = json.loads(done.read_text(encoding="utf-8"))
            progress(budget(args))
        else:
            summary = train_one(args, agent, seed, run_dir, progress)
            atomic_write_json(done, summary)
        rows.append(summary)
        if bar is None:
            print(f"{agent} seed {seed}: greedy success {summary['greedy_success']:.0%}, "
                  f"{summary['train_collisions']} training collisions, "
                  f"{summary['wall_s']:.0f} s", flush=True)
    if bar is not None:
        bar.render_finish()
    fields = list(dict.fromkeys(k for r in rows for k in r if k != "versions"))
    atomic_write_text(out / "results.csv", to_csv(rows, fields))
    atomic_write_text(out / "results.md", f"{table(rows)}\nPer run:\n\n{table(rows, per_run=True)}")
    print(table(rows), end="")
    print(f"wrote {out}/results.md, results.csv and one folder per run")


if __name__ == "__main__":
    main()
