"""Same seeds, same trial, step by step (Gymnasium's determinism check), for each EA strategy;
other seeds give another trial."""

from __future__ import annotations

import random

import pytest

from sim import N_ACTIONS, Event, TrialResult, WorldParams, make_escape_strategy, run_trial

# The EA starts within the CA's sight, so flee and random act from step 1.
PARAMS = WorldParams(ca_start=(150.0, 250.0), ea_start=(250.0, 250.0), e_ca0=600.0)


class RandomPolicy:
    def __init__(self, rng: random.Random) -> None:
        self.rng = rng
        self.rewards: list[tuple[Event, ...]] = []

    def select(self, inputs: tuple[int, ...]) -> int:
        return self.rng.randrange(N_ACTIONS)

    def reward(self, events: tuple[Event, ...]) -> None:
        self.rewards.append(events)


def rollout(strategy: str, ca_seed: int, ea_seed: int) -> tuple[TrialResult, list]:
    policy = RandomPolicy(random.Random(ca_seed))
    result = run_trial(
        PARAMS,
        policy,
        make_escape_strategy(strategy, PARAMS),
        random.Random(ea_seed),
        record=True,
    )
    return result, policy.rewards


@pytest.mark.parametrize("strategy", ["static", "flee", "random"])
def test_same_seeds_same_trial_step_by_step(strategy: str) -> None:
    (a, rewards_a), (b, rewards_b) = rollout(strategy, 1, 2), rollout(strategy, 1, 2)
    ta, tb = a.trajectory, b.trajectory
    assert ta is not None and tb is not None
    assert ta.steps == tb.steps == a.steps
    for t in range(ta.steps):  # step by step first, for a readable failure
        assert (ta.ca_x[t + 1], ta.ca_y[t + 1], ta.ea_x[t + 1], ta.ea_y[t + 1]) == (
            tb.ca_x[t + 1],
            tb.ca_y[t + 1],
            tb.ea_x[t + 1],
            tb.ea_y[t + 1],
        ), t
        assert (ta.ca_action[t], ta.ea_action[t], ta.ca_inputs[t], ta.events[t]) == (
            tb.ca_action[t],
            tb.ea_action[t],
            tb.ca_inputs[t],
            tb.events[t],
        ), t
        assert ta.energy[t + 1] == tb.energy[t + 1], t
    assert ta == tb
    assert a == b  # success, steps, energy, touches, events, trajectory
    assert rewards_a == rewards_b


@pytest.mark.parametrize("strategy", ["static", "flee", "random"])
def test_another_ca_seed_gives_another_trial(strategy: str) -> None:
    a, _ = rollout(strategy, 1, 2)
    b, _ = rollout(strategy, 3, 2)
    assert a.trajectory is not None and b.trajectory is not None
    assert a.trajectory.ca_action != b.trajectory.ca_action
    assert a.trajectory.ca_x != b.trajectory.ca_x


@pytest.mark.parametrize("strategy", ["flee", "random"])
def test_another_ea_seed_gives_another_ea_path(strategy: str) -> None:
    a, _ = rollout(strategy, 1, 2)
    b, _ = rollout(strategy, 1, 5)
    assert a.trajectory is not None and b.trajectory is not None
    assert a.trajectory.ea_action != b.trajectory.ea_action
    assert a.trajectory.ea_x != b.trajectory.ea_x


def test_static_ea_ignores_its_rng() -> None:
    a, _ = rollout("static", 1, 2)
    b, _ = rollout("static", 1, 5)
    assert a == b


def test_trajectory_head_keeps_the_first_steps_of_every_list() -> None:
    result, _ = rollout("random", 3, 4)
    traj = result.trajectory
    assert traj is not None and traj.steps > 10
    head = traj.head(10)
    assert head.steps == 10 and len(head.ca_x) == len(head.energy) == 11
    assert head.wall_touches == traj.wall_touches[:10] and head.events == traj.events[:10]
    assert head.captured is False
    assert traj.head(traj.steps) == traj
