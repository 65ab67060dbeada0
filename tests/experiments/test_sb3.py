"""Stable-Baselines3 and SuperSuit as clients (issue 24 item 3): docs/env.md's two examples at a
small budget. PPO trains on ``PursuitEnv(hold_actions=True)`` and on the parallel env through
SuperSuit's vector env; each run logs ``rollout/success_rate`` from ``info["is_success"]``,
its losses are finite, and one seed gives the same log and the same weights twice.

Needs the ``sb3`` extra (a CPU torch first: docs/env.md); skipped without it. CI runs these
with ``pytest -m sb3`` after installing it (.ci/run)."""

from __future__ import annotations

import csv
import json
import math
import sys
import warnings
from pathlib import Path
from typing import Any

import pytest

from experiments.envs import PursuitEnv
from experiments.envs.parallel import PursuitParallelEnv

pytestmark = [pytest.mark.slow, pytest.mark.sb3]

try:
    import stable_baselines3
    import torch
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.utils import set_random_seed

    # By name: pytest's collection probes module globals, and supersuit's module __getattr__
    # raises ImportError for names it lacks (__wrapped__).
    from supersuit import concat_vec_envs_v1, pettingzoo_env_to_vec_env_v1
except ImportError as missing:  # the extra is optional: the README's test command lacks it
    pytest.skip(f"needs the sb3 extra ({missing.name} missing): pip install torch==2.13.0 "
                "(a CPU build), then pip install -e '.[sb3]'", allow_module_level=True)

#: What the log holds besides timings (which differ run to run).
TIMING = ("time/fps", "time/time_elapsed")
LOSSES = ("train/loss", "train/value_loss", "train/policy_gradient_loss", "train/entropy_loss")


def _log(folder: Path) -> list[dict[str, str]]:
    with open(folder / "progress.csv", newline="") as file:
        return [{k: v for k, v in row.items() if k not in TIMING} for row in csv.DictReader(file)]


def _weights(model: Any) -> list[list[float]]:
    return [p.detach().flatten().tolist() for p in model.policy.parameters()]


def _ppo_on_pursuit_env(folder: Path, seed: int) -> tuple[list[dict[str, str]], Any]:
    """docs/env.md's PPO example at 2048 steps (episodes cut at 600 world steps)."""
    torch.set_num_threads(1)
    env = PursuitEnv(task="a", hold_actions=True, max_steps=600)
    model = stable_baselines3.PPO("MlpPolicy", env, n_steps=512, batch_size=128, n_epochs=2,
                                  seed=seed, device="cpu")
    model.set_logger(configure(str(folder), ["csv"]))
    model.learn(total_timesteps=2048)
    return _log(folder), model


def _ppo_through_supersuit(folder: Path, seed: int) -> tuple[list[dict[str, str]], Any]:
    """docs/env.md's SuperSuit example: one policy shared by the CA and the EA, 4 copies."""
    torch.set_num_threads(1)
    env = PursuitParallelEnv(task="b", ea="agent", max_cycles=100)
    vec = pettingzoo_env_to_vec_env_v1(env)
    vec = concat_vec_envs_v1(vec, 4, num_cpus=0, base_class="stable_baselines3")
    # PPO(..., seed=s) calls vec.seed(s), which SuperSuit 3.11's wrapper lacks; seed torch
    # and the spaces through set_random_seed and the envs through the first reset instead.
    set_random_seed(seed)
    model = stable_baselines3.PPO("MlpPolicy", vec, n_steps=128, batch_size=128, n_epochs=2,
                                  device="cpu")
    model.set_logger(configure(str(folder), ["csv"]))
    model.learn(total_timesteps=2048)
    return _log(folder), model


def _check(log: list[dict[str, str]]) -> None:
    rates = [float(r["rollout/success_rate"]) for r in log if r.get("rollout/success_rate")]
    assert rates, "rollout/success_rate never logged: no is_success reached SB3"
    assert all(0.0 <= r <= 1.0 for r in rates)
    trained = [r for r in log if r.get("train/loss")]
    assert trained
    for row in trained:
        assert all(math.isfinite(float(row[k])) for k in LOSSES), row


@pytest.mark.parametrize("run", [_ppo_on_pursuit_env, _ppo_through_supersuit])
def test_ppo_runs_logs_success_has_finite_losses_and_repeats(run: Any, tmp_path: Path) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # torch's and SB3's own
        first, model_1 = run(tmp_path / "1", 0)
        second, model_2 = run(tmp_path / "2", 0)
    _check(first)
    assert first == second
    assert _weights(model_1) == _weights(model_2)


def _baselines() -> Any:
    import importlib.util

    path = Path(__file__).parents[2] / "benchmarks" / "sb3_baselines.py"
    spec = importlib.util.spec_from_file_location("sb3_baselines", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    # Registered first: its dataclass resolves its annotations through sys.modules.
    sys.modules.setdefault("sb3_baselines", module)
    spec.loader.exec_module(module)
    return sys.modules["sb3_baselines"]


def test_sb3_baselines_runs_resumes_per_run_and_repeats(tmp_path: Path,
                                                        capsys: pytest.CaptureFixture[str]
                                                        ) -> None:
    """benchmarks/sb3_baselines.py at a tiny budget (6 episodes of a 300-energy world): each
    run's file, the table, a rerun that skips every finished run, and a run made again
    (its file removed) that gives the same numbers."""
    bench = _baselines()
    argv = ["--methods", "ppo,dqn,ps", "--tasks", "a", "--seeds", "1", "--episodes", "6",
            "--set", "sim.e_ca0=300", "--out", str(tmp_path)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        assert bench.main(argv) == 0
        first = {p.name: json.loads(p.read_text()) for p in (tmp_path / "runs").iterdir()}
        assert sorted(first) == ["dqn-a-s0.json", "ppo-a-s0.json", "ps-a-s0.json"]
        for row in first.values():
            assert row["episodes"] == 6 and row["world_steps"] > 6
            assert 0.0 <= row["success_first_half"] <= 1.0
        table = (tmp_path / "table.md").read_text()
        assert table.count("\n") == 5 and "| ppo | a | 1 |" in table
        capsys.readouterr()
        assert bench.main(argv) == 0
        assert capsys.readouterr().out.count("done already") == 3
        (tmp_path / "runs" / "ppo-a-s0.json").unlink()
        assert bench.main(argv) == 0
    again = json.loads((tmp_path / "runs" / "ppo-a-s0.json").read_text())
    assert {k: v for k, v in again.items() if k != "seconds"} == {
        k: v for k, v in first["ppo-a-s0.json"].items() if k != "seconds"}


def test_dqn_explores_over_its_schedule_not_over_the_learn_budget() -> None:
    """A run stops by episodes, so learn() gets a budget it never reaches; DQN's epsilon must
    still fall over SB3's default 10% of a run of SCHEDULE_STEPS_PER_EPISODE steps per
    episode, not over 10% of that budget (which kept it near 1: a random policy)."""
    bench = _baselines()
    model = _dqn(bench, episodes=40)
    steps = 0.1 * bench.SCHEDULE_STEPS_PER_EPISODE * 40
    assert model.exploration_schedule(1 - steps / bench.LEARN_BUDGET) == pytest.approx(
        model.exploration_final_eps)
    assert model.exploration_schedule(1 - steps / 2 / bench.LEARN_BUDGET) > 0.5


def _dqn(bench: Any, episodes: int) -> Any:
    from stable_baselines3 import DQN

    from experiments.config import load_config
    from experiments.envs import PursuitEnv

    env = PursuitEnv(load_config(), hold_actions=True)
    return DQN("MlpPolicy", env, seed=0, device="cpu",
               **bench.schedule_settings("dqn", episodes))
