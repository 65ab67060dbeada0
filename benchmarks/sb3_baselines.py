"""Stable-Baselines3 PPO and DQN beside the project's ``ps`` and ``q`` on tasks a, b, c: the
success rate in each half of a run's episodes (episodes 1..N/2 and N/2+1..N), the world steps
the run used, per method x task over seeds (issue 24 item 3; docs/learners.md).

A run is one (method, task, seed): ``ps`` and ``q`` are ``pursuit-bn run`` runs (one trial
is one episode); ``ppo`` and ``dqn`` train SB3's model with its default settings on
``PursuitEnv(task, hold_actions=True)`` (one ``step`` per selection of the paper's rule) until
N episodes have ended, with one torch thread. Each finished run is written to
``OUT/runs/<method>-<task>-s<seed>.json`` and skipped by a rerun (resumable per run: an
interrupted table continues where it stopped); the table is made from those files into
``OUT/table.md``.

The BN improvement of ``ps+bn`` and ``q+bn`` boosts entries of a strength or value table; a
neural policy has no such table, so SB3 is a baseline here, not a host for the method.

Needs the ``sb3`` extra (a CPU torch first, docs/env.md). Run:
``python benchmarks/sb3_baselines.py --out benchmarks-out/sb3`` (the full table: 4 methods x 3
tasks x 3 seeds x 2000 episodes, about an hour on 2 cores; ``--help`` for a smaller one).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import time
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

# Run as a script, Python puts benchmarks/ first on the path; put the checkout's root before
# any installed copy so the benchmark measures the code beside it.
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from experiments.config import Config, load_config, with_method, with_task

METHODS = ("ppo", "dqn", "ps", "q")
TASKS = ("a", "b", "c")
#: A run stops when its episodes have ended (a callback), so ``learn`` gets a budget it never
#: reaches. SB3 sets DQN's epsilon schedule from that budget (1 to 0.05 over its first 10%):
#: at this budget epsilon would stay near 1, a random policy, for the whole run. So DQN's
#: schedule is SB3's default for a run of SCHEDULE_STEPS_PER_EPISODE env steps per episode
#: (50 000 steps of exploration over 2000 episodes). PPO's defaults depend on no budget.
LEARN_BUDGET = 10**9
SCHEDULE_STEPS_PER_EPISODE = 250


@dataclass(frozen=True)
class RunRow:
    """One finished run: its success per half and the world steps it used."""

    method: str
    task: str
    seed: int
    episodes: int
    success_first_half: float
    success_second_half: float
    world_steps: int
    seconds: float


def _halves(successes: Sequence[bool]) -> tuple[float, float]:
    """The success rate of the first and the second half (the first half is the shorter
    for an odd count).

    >>> _halves([False, True, True, True])
    (0.5, 1.0)
    """
    half = len(successes) // 2
    first, second = successes[:half], successes[half:]
    return (sum(first) / len(first) if first else 0.0, sum(second) / len(second))


def run_table_learner(config: Config, method: str, task: str, seed: int,
                      episodes: int) -> tuple[list[bool], int]:
    """``ps`` or ``q``: the project's run, one trial per episode."""
    from experiments.run.runner import run

    cfg = with_task(with_method(config, method), task)
    cfg = load_config(base=_sections(cfg), options={  # improve_at: unused without +bn
        "experiment.trials": ("--episodes", episodes),
        "experiment.improve_at": ("--episodes", min(cfg.experiment.improve_at, episodes))})
    result = run(cfg, seed)
    records = result.records
    return [r.success for r in records], sum(r.steps for r in records)


def _sections(config: Config) -> dict[str, Any]:
    from experiments.config import to_dict

    return to_dict(config)


def run_sb3(config: Config, method: str, task: str, seed: int,
            episodes: int) -> tuple[list[bool], int]:
    """``ppo`` or ``dqn``: SB3's model, default settings, on the held-action env until
    ``episodes`` episodes have ended."""
    import torch
    from stable_baselines3 import DQN, PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import Logger

    from experiments.envs import PursuitEnv

    torch.set_num_threads(1)

    class Episodes(BaseCallback):  # type: ignore[misc]
        """Counts episodes and world steps; stops the training at ``episodes``."""

        def __init__(self) -> None:
            super().__init__()
            self.successes: list[bool] = []
            self.world_steps = 0

        def _on_step(self) -> bool:
            for info, done in zip(self.locals["infos"], self.locals["dones"], strict=True):
                self.world_steps += int(info["world_steps"])
                if done:
                    self.successes.append(bool(info["is_success"]))
            return len(self.successes) < episodes

    env = PursuitEnv(with_task(config, task), hold_actions=True)
    model_class = PPO if method == "ppo" else DQN
    model = model_class("MlpPolicy", env, seed=seed, device="cpu", verbose=0,
                        **schedule_settings(method, episodes))
    # A logger with no outputs: SB3's default one makes a /tmp/SB3-<time> folder per run.
    model.set_logger(Logger(folder=None, output_formats=[]))
    counter = Episodes()
    model.learn(total_timesteps=LEARN_BUDGET, callback=counter)
    return counter.successes[:episodes], counter.world_steps


def schedule_settings(method: str, episodes: int) -> dict[str, float]:
    """The settings that make SB3's default schedules those of a run of
    ``SCHEDULE_STEPS_PER_EPISODE * episodes`` env steps (not of ``LEARN_BUDGET``).

    >>> schedule_settings("dqn", 2000)["exploration_fraction"] * LEARN_BUDGET
    50000.0
    >>> schedule_settings("ppo", 2000)
    {}
    """
    if method != "dqn":
        return {}
    return {"exploration_fraction": 0.1 * SCHEDULE_STEPS_PER_EPISODE * episodes / LEARN_BUDGET}


def one_run(config: Config, method: str, task: str, seed: int, episodes: int) -> RunRow:
    """Play one run and summarise it."""
    start = time.perf_counter()
    play = run_sb3 if method in ("ppo", "dqn") else run_table_learner
    successes, world_steps = play(config, method, task, seed, episodes)
    first, second = _halves(successes)
    return RunRow(method, task, seed, len(successes), first, second, world_steps,
                  round(time.perf_counter() - start, 1))


def run_path(out: Path, method: str, task: str, seed: int) -> Path:
    """Where a finished run is kept."""
    return out / "runs" / f"{method}-{task}-s{seed}.json"


def table(rows: Sequence[RunRow]) -> str:
    """The markdown table: per method x task, the mean over seeds of each half's success
    (min..max) and the mean world steps."""
    lines = ["| method | task | seeds | success, first half | success, second half | "
             "world steps (mean) |", "|---|---|---:|---|---|---:|"]
    keys = sorted({(r.method, r.task) for r in rows},
                  key=lambda k: (METHODS.index(k[0]), TASKS.index(k[1])))
    for method, task in keys:
        group = [r for r in rows if (r.method, r.task) == (method, task)]

        def cell(values: list[float]) -> str:
            return f"{statistics.mean(values):.3f} ({min(values):.3f}..{max(values):.3f})"

        lines.append(f"| {method} | {task} | {len(group)} | "
                     f"{cell([r.success_first_half for r in group])} | "
                     f"{cell([r.success_second_half for r in group])} | "
                     f"{statistics.mean(r.world_steps for r in group):,.0f} |")
    return "\n".join(lines) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--methods", default=",".join(METHODS), help="comma-separated")
    parser.add_argument("--tasks", default=",".join(TASKS), help="comma-separated")
    parser.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 (default 3)")
    parser.add_argument("--episodes", type=int, default=2000, help="per run (default 2000)")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="a config override, as pursuit-bn's --set (e.g. sim.e_ca0=300)")
    parser.add_argument("--out", type=Path, default=Path("benchmarks-out/sb3"))
    args = parser.parse_args(argv)
    methods = args.methods.split(",")
    tasks = args.tasks.split(",")
    bad = [m for m in methods if m not in METHODS] + [t for t in tasks if t not in TASKS]
    if bad or args.seeds < 1 or args.episodes < 2:
        parser.error(f"methods of {METHODS}, tasks of {TASKS}, --seeds >= 1, --episodes >= 2"
                     f"{'; unknown: ' + ', '.join(bad) if bad else ''}")
    config = load_config(overrides=args.set)
    rows = []
    for method in methods:
        for task in tasks:
            for seed in range(args.seeds):
                path = run_path(args.out, method, task, seed)
                if path.is_file():
                    row = RunRow(**json.loads(path.read_text()))
                    if row.episodes == args.episodes:
                        print(f"{path.name}: done already")
                        rows.append(row)
                        continue
                row = one_run(config, method, task, seed, args.episodes)
                path.parent.mkdir(parents=True, exist_ok=True)
                tmp = path.with_suffix(".tmp")
                tmp.write_text(json.dumps(asdict(row), indent=1) + "\n")
                os.replace(tmp, path)  # a run is kept whole or not at all
                print(f"{path.name}: success {row.success_first_half:.3f} then "
                      f"{row.success_second_half:.3f}, {row.world_steps} world steps, "
                      f"{row.seconds} s", flush=True)
                rows.append(row)
    text = table(rows)
    (args.out / "table.md").write_text(text)
    print(text, end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
