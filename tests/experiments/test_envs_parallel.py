"""The PettingZoo environment (issue 13): PettingZoo's API and seed tests, its agents and spaces
per ``ea``, the EA's reward as the negation of the CA's capture, detect and lose-sight rewards,
the same trial as sim.TrialStepper for both agents' actions, and rgb_array frames."""

from __future__ import annotations

import random
import warnings

import numpy as np
import pytest

pytest.importorskip("pettingzoo")

with warnings.catch_warnings():
    # pettingzoo.test imports its own classic connect_four_v3 by the deprecated module path.
    warnings.simplefilter("ignore", DeprecationWarning)
    from pettingzoo.test import parallel_api_test, parallel_seed_test

from gymnasium.utils import seeding

from experiments.envs.common import ea_stream
from experiments.envs.parallel import EA_CHOICES, PursuitParallelEnv, parallel_env
from renderers import CA_COLOR, EA_COLOR
from sim import N_ACTIONS, TrialStepper, make_escape_strategy

WALK_E, RUN_E, RUN_W = 3, 11, 15


@pytest.mark.parametrize("ea", EA_CHOICES)
def test_pettingzoos_api_and_seed_tests_pass(ea: str) -> None:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        # Enough cycles to reach the end of the episode (at most 2000 steps) twice.
        parallel_api_test(PursuitParallelEnv(task="c", ea=ea), num_cycles=2500)
        parallel_seed_test(lambda: parallel_env(task="c", ea=ea, max_steps=300))
    assert [str(w.message) for w in caught] == []


def test_agents_and_spaces_follow_ea() -> None:
    both = PursuitParallelEnv(task="a", ea="agent")
    assert both.possible_agents == ["ca", "ea"]
    assert both.observation_space("ea") is both.observation_space("ea")
    assert both.action_space("ca").n == N_ACTIONS and both.observation_space("ca").n == 25
    assert both.observation_space("ca") is not PursuitParallelEnv().observation_space("ca")
    for ea in ("static", "flee", "random"):
        assert PursuitParallelEnv(task="a", ea=ea).possible_agents == ["ca"]
    assert PursuitParallelEnv(task="b").ea == "flee"  # the task's strategy by default
    with pytest.raises(ValueError, match="agent"):
        both.action_space("pursuer_0")
    with pytest.raises(ValueError, match="ea = 'smart'"):
        PursuitParallelEnv(ea="smart")
    one = PursuitParallelEnv(ea="flee")
    one.reset(seed=0)
    with pytest.raises(ValueError, match="no action for ca"):
        one.step({})


def test_the_eas_reward_negates_the_cas_capture_detect_and_lose_sight() -> None:
    env = PursuitParallelEnv({"sim": {"ca_start": [7.0, 250.0], "ea_start": [120.0, 250.0]}},
                             ea="agent")
    env.reset(seed=0)
    env.step({"ca": RUN_W, "ea": 0})
    _, rewards, _, _, infos = env.step({"ca": RUN_W, "ea": 0})  # the CA's wall touch only
    assert (rewards, infos["ea"]["events"]) == ({"ca": -5.0, "ea": 0.0}, ("wall_touch",))
    # The EA walks east: out of sight at 140 (the CA sits at x = 3): lose sight.
    for _ in range(200):
        _, rewards, _, _, infos = env.step({"ca": 0, "ea": WALK_E})
        if infos["ca"]["events"]:
            break
    assert infos["ca"]["events"] == ("lose_sight",) and infos["ea"]["ea_position"][0] > 143
    assert rewards == {"ca": -5.0, "ea": 5.0}
    _, rewards, _, _, infos = env.step({"ca": RUN_E, "ea": 0})  # and back in sight
    assert (rewards, infos["ca"]["events"]) == ({"ca": 5.0, "ea": -5.0}, ("detect",))
    while True:
        _, rewards, terminations, truncations, infos = env.step({"ca": RUN_E, "ea": 0})
        if terminations["ca"]:
            break
    assert infos["ca"]["events"] == ("capture",) and rewards == {"ca": 5.0, "ea": -5.0}
    assert terminations == {"ca": True, "ea": True} and truncations == {"ca": False, "ea": False}
    assert env.agents == []
    with pytest.raises(RuntimeError, match="reset"):
        env.step({"ca": 0, "ea": 0})


@pytest.mark.parametrize("ea", EA_CHOICES)
def test_both_agents_actions_play_trial_steppers_trial(ea: str) -> None:
    env = PursuitParallelEnv({"sim": {"ea_start": [250.0, 250.0], "e_ca0": 700.0}}, ea=ea)
    observations, infos = env.reset(seed=3)
    params = env.params
    escape = None if ea == "agent" else make_escape_strategy(ea, params)
    plain = TrialStepper(params, escape, ea_stream(seeding.np_random(3)[0]))
    moves = random.Random(5)
    actions = {"ca": 0, "ea": 0}
    while env.agents:
        for agent in actions:
            if moves.random() < 0.1:
                actions[agent] = moves.randrange(N_ACTIONS)
        observations, _, _, truncations, infos = env.step(
            {a: actions[a] for a in env.possible_agents})
        step = plain.step(actions["ca"], actions["ea"] if ea == "agent" else None)
        assert infos["ca"]["events"] == tuple(e.name.lower() for e in step.events)
        assert (infos["ca"]["ca_position"], infos["ca"]["ea_position"]) == (
            plain.ca_position, plain.ea_position)
        assert infos["ca"]["energy"] == step.energy
        assert observations["ca"].tolist() == [(step.ca_inputs >> i) & 1 for i in range(25)]
        if ea == "agent":
            assert observations["ea"].tolist() == [(step.ea_inputs >> i) & 1 for i in range(25)]
        assert truncations["ca"] == (step.done and not step.captured)
    assert plain.done


def test_rgb_array_frames_show_both_agents() -> None:
    env = PursuitParallelEnv(ea="agent", render_mode="rgb_array")
    env.reset(seed=0)
    for _ in range(10):
        _, _, _, _, infos = env.step({"ca": RUN_E, "ea": RUN_W})
    frame = env.render()
    assert frame is not None and frame.shape == (560, 500, 3) and frame.dtype == np.uint8
    (cx, cy), (ex, ey) = infos["ca"]["ca_position"], infos["ca"]["ea_position"]
    assert (cx, ex) == (170.0, 330.0)
    assert tuple(frame[int(500 - cy), int(cx)]) == CA_COLOR
    assert tuple(frame[int(500 - ey), int(ex)]) == EA_COLOR
    with pytest.warns(UserWarning, match="render_mode"):
        assert PursuitParallelEnv().render() is None
