"""A reset world (World.reset, reused by run_trial across trials) plays every trial exactly as
a fresh world does, whatever state the previous trial left it in (a capture, a body pressed
into a wall, contacts in force)."""

from __future__ import annotations

import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sim_helpers import Logged, configs

from sim import WorldParams, make_escape_strategy, run_trial
from sim.world import World


def sequence(params: WorldParams, task: str, seed: int, trials: int, *, reuse: bool) -> list:
    """``trials`` trials in a row, one policy and EA rng throughout (as a run does)."""
    policy = Logged(seed, stick=0.7)
    escape = make_escape_strategy(task, params)
    rng = random.Random(seed + 1)
    out = []
    for _ in range(trials):
        # The default: the world of the last trial, reset; else a fresh World every trial.
        world = None if reuse else World(params)
        out.append(run_trial(params, policy, escape, rng, world=world))
    return [out, policy.calls, rng.getstate()]


@pytest.mark.parametrize("task", ["static", "flee", "random"])
def test_reused_worlds_play_as_fresh_ones(task: str) -> None:
    # Starts near a wall and near each other: trials end in captures and in wall contacts.
    params = WorldParams(ca_start=(20.0, 30.0), ea_start=(60.0, 40.0), e_ca0=400.0)
    assert sequence(params, task, 3, 25, reuse=True) == sequence(params, task, 3, 25, reuse=False)


def test_a_reset_world_is_at_its_start() -> None:
    params = WorldParams(ca_start=(8.0, 250.0))
    world = World(params)
    for _ in range(10):  # into the west wall: a contact in force
        world.ca.velocity = (-1.0, 0.0)
        world.space.step(1.0)
    assert world.log.ca_contacts == 1
    world.reset()
    assert tuple(world.ca.position) == (8.0, 250.0) and tuple(world.ca.velocity) == (0.0, 0.0)
    assert tuple(world.ea.position) == params.ea_start
    assert (world.log.ca_contacts, world.log.wall_touches, world.log.captured) == (0, 0, False)
    assert len(world.space.bodies) == 2 and len(world.space.shapes) == 6
    # The bodies are kept: the contact solver's bias velocity from the wall contact is gone
    # (a body at rest does not move).
    world.space.step(1.0)
    assert tuple(world.ca.position) == (8.0, 250.0) and tuple(world.ca.velocity) == (0.0, 0.0)


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params=configs(), task=st.sampled_from(["static", "flee", "random"]),
       seed=st.integers(0, 10**6))
def test_any_config_reused_worlds_play_as_fresh_ones(
    params: WorldParams, task: str, seed: int
) -> None:
    assert sequence(params, task, seed, 4, reuse=True) == sequence(params, task, seed, 4,
                                                                   reuse=False)
