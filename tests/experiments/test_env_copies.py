"""Both environments pickle and deep-copy, mid-episode too (issue 22): a copy continues with the
same observations, rewards, terminations and infos as the original for the same actions, the
next episodes included, also when taken while the CA is pressed into a wall (pymunk saves no
contact state: a copy rebuilt from positions would count a new wall touch)."""

from __future__ import annotations

import copy
import pickle
import random
from typing import Any

import numpy as np
import pytest

pytest.importorskip("gymnasium")
pytest.importorskip("pettingzoo")

from experiments.envs import PursuitEnv
from experiments.envs.parallel import PursuitParallelEnv
from sim import ACTION_NAMES

NEAR: dict[str, Any] = {"sim.ca_start": [30.0, 60.0], "sim.ea_start": [120.0, 90.0],
                        "sim.e_ca0": 500.0}
WEST = ACTION_NAMES.index("walk_W")


def twin_of(env: Any, how: str) -> Any:
    return pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)


def plain(value: Any) -> Any:
    """Observations as lists, so that results compare with ==."""
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, dict):
        return {k: plain(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return tuple(plain(v) for v in value)
    return value


def rest(env: PursuitEnv, moves: random.Random, episodes: int = 2) -> list[Any]:
    out: list[Any] = []
    for _ in range(episodes):
        done = False
        while not done:
            result = env.step(moves.randrange(17))
            out.append(plain(result))
            done = result[2] or result[3]
        out.append(plain(env.reset()))  # the next episode's stream comes from np_random
    return out


@pytest.mark.parametrize("task", ["a", "b", "c"])
@pytest.mark.parametrize("hold", [False, True])
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_copied_env_continues_as_the_original(task: str, hold: bool, how: str) -> None:
    env = PursuitEnv(NEAR, task=task, hold_actions=hold, observe_energy=True)
    env.reset(seed=7)
    moves = random.Random(1)
    for _ in range(25 if hold else 150):
        _, _, terminated, truncated, _ = env.step(moves.randrange(17))
        if terminated or truncated:
            env.reset()
    twin = twin_of(env, how)
    state = moves.getstate()
    original = rest(env, moves)
    moves.setstate(state)
    assert rest(twin, moves) == original


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_copy_taken_in_a_wall_contact_touches_no_wall_again(how: str) -> None:
    env = PursuitEnv({"sim.ca_start": [12.0, 250.0]}, task="a")
    env.reset(seed=0)
    touches = sum(env.step(WEST)[4]["wall_touches"] for _ in range(10))
    assert touches == 1  # pressed into the west wall now
    twin = twin_of(env, how)
    for _ in range(30):
        a, b = plain(env.step(WEST)), plain(twin.step(WEST))
        assert a == b and a[4]["wall_touches"] == 0


@pytest.mark.parametrize("ea", ["agent", "flee"])
@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_a_copied_parallel_env_continues_as_the_original(ea: str, how: str) -> None:
    env = PursuitParallelEnv(NEAR, ea=ea)
    env.reset(seed=3)
    moves = random.Random(2)

    def act() -> dict[str, int]:
        return {agent: moves.randrange(17) for agent in env.possible_agents}

    for _ in range(120):
        env.step(act())
        if not env.agents:
            env.reset()
    twin = twin_of(env, how)
    state = moves.getstate()
    original, copied = [], []
    for target, out in ((env, original), (twin, copied)):
        moves.setstate(state)
        for _ in range(300):
            if not target.agents:
                out.append(plain(target.reset()))
            out.append(plain(target.step({a: moves.randrange(17)
                                          for a in target.possible_agents})))
    assert copied == original
