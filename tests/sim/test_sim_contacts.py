"""Exact numbers of capture and wall-touch contacts for scripted moves (like pymunk's own
handler tests), straight on a World and through run_trial.

Geometry used throughout: pymunk reports a contact only when two shapes *overlap*; centres
exactly 2 * radius apart (or a centre exactly radius from a wall line) touch but do not
collide. So with a gap g = distance - 2 * radius closed at v per step, the contact begins at
step floor(g / v) + 1 (the first step with distance < 2 * radius). The collision slop is 0
(see World), so it does not shift these steps; a body pressed into a wall overlaps it by
exactly its speed."""

from __future__ import annotations

import math
import random
from itertools import pairwise

import pytest

from sim import (
    ACTION_NAMES,
    Event,
    TrialResult,
    World,
    WorldParams,
    make_escape_strategy,
    run_trial,
)

S2 = math.sqrt(2.0)


class Always:
    """A CA policy that always picks the same action and keeps the reward calls."""

    def __init__(self, action: str) -> None:
        self.action = ACTION_NAMES.index(action)
        self.selects = 0
        self.rewards: list[tuple[Event, ...]] = []

    def select(self, inputs: tuple[int, ...]) -> int:
        self.selects += 1
        return self.action

    def reward(self, events: tuple[Event, ...]) -> None:
        self.rewards.append(events)


def trial(params: WorldParams, action: str) -> tuple[Always, TrialResult]:
    policy = Always(action)
    result = run_trial(
        params, policy, make_escape_strategy("static", params), random.Random(0), record=True
    )
    return policy, result


def push(world: World, velocity: tuple[float, float], steps: int) -> list[tuple[int, int]]:
    """Step with a fixed CA velocity; (wall_touches, ca_contacts) after each step."""
    seen = []
    for _ in range(steps):
        world.ca.velocity = velocity
        world.space.step(1.0)
        seen.append((world.log.wall_touches, world.log.ca_contacts))
    return seen


# ---- World ----


def test_world_walk_into_the_west_wall_begins_one_contact_at_step_6() -> None:
    world = World(WorldParams(ca_start=(10.0, 250.0)))
    seen = push(world, (-1.0, 0.0), 100)
    # x = 9, 8, 7, 6, 5 (touching, no overlap) then 4: the contact begins at step 6 and holds
    # while the CA keeps pushing, without any further begin.
    assert seen[:5] == [(0, 0)] * 5
    assert seen[5:] == [(1, 1)] * 95
    assert world.ca.position.x == pytest.approx(4.0, abs=1e-12)  # overlap = exactly the speed
    assert not world.log.captured
    assert world.log.ea_contacts == 0
    # Walk away: separate on the first step (the overlap is pushed out as well).
    assert push(world, (1.0, 0.0), 3) == [(1, 0)] * 3


def test_world_three_visits_to_a_wall_are_three_begins_and_three_separates() -> None:
    world = World(WorldParams(ca_start=(10.0, 250.0)))
    for visit in range(1, 4):
        seen = push(world, (-1.0, 0.0), 20)
        assert seen[-1] == (visit, 1)
        seen = push(world, (1.0, 0.0), 10)
        assert seen[-1] == (visit, 0)
    assert world.log.wall_touches == 3


def test_world_sliding_along_a_wall_into_the_corner() -> None:
    world = World(WorldParams(ca_start=(20.0, 40.0)))
    s = math.sqrt(0.5)
    seen = push(world, (-s, -s), 79)
    # West wall: first step with 20 - t * s < 5 is t = 22. Then it slides south (no friction,
    # no flicker of contacts) until 40 - t * s < 5 at t = 50: the south wall begins too.
    assert seen[:21] == [(0, 0)] * 21
    assert seen[21:49] == [(1, 1)] * 28
    assert seen[49:] == [(2, 2)] * 30
    # Leave the corner: both contacts separate in the same step; begins == separates.
    assert push(world, (s, s), 2) == [(2, 0), (2, 0)]


@pytest.mark.parametrize(
    ("gap_start", "velocity", "capture_step"),
    [
        (20.0, (1.0, 0.0), 11),  # gap 10 at 1/step: step 10 touching, step 11 overlapping
        (20.0, (2.0, 0.0), 6),  # gap 10 at 2/step: step 5 touching, step 6
        (20.5, (1.0, 0.0), 11),  # gap 10.5: step 11 leaves distance 9.5
        (23.0, (2.0, 0.0), 7),  # gap 13: distance 11 after step 6, 9 after step 7
    ],
)
def test_world_capture_step_from_the_gap(
    gap_start: float, velocity: tuple[float, float], capture_step: int
) -> None:
    world = World(WorldParams(ca_start=(150.0, 250.0), ea_start=(150.0 + gap_start, 250.0)))
    steps = 0
    while not world.log.captured and steps < 30:
        world.ca.velocity = velocity
        world.space.step(1.0)
        steps += 1
    assert steps == capture_step
    assert world.log.wall_touches == 0


def test_world_ea_wall_contacts_are_not_ca_touches() -> None:
    world = World(WorldParams(ea_start=(490.0, 250.0)))
    for _ in range(10):
        world.ea.velocity = (1.0, 0.0)
        world.space.step(1.0)
    assert world.log.ea_contacts == 1  # 490 + t > 495 from t = 6
    assert world.log.wall_touches == 0
    assert world.log.ca_contacts == 0
    assert not world.log.captured


# ---- run_trial ----


def test_trial_walk_into_the_west_wall() -> None:
    policy, result = trial(WorldParams(ca_start=(10.0, 250.0)), "walk_W")
    # One WALL_TOUCH at step 6; then E_walk + E_- = 4 every step: 2000 - 5 = 1995 after
    # step 5, 498 steps of 4 leave 3, the 499th is charged the 3 left: 5 + 499 = 504 steps.
    assert result.events == ((6, Event.WALL_TOUCH),)
    assert policy.rewards == [(Event.WALL_TOUCH,)]
    assert result.wall_touches == 1
    assert not result.success
    assert result.steps == 504
    assert result.energy_left == 0.0
    costs = [a - b for a, b in pairwise(result.trajectory.energy)]
    assert costs == [1.0] * 5 + [4.0] * 498 + [3.0]


def test_trial_walk_diagonally_into_the_corner_touches_two_walls_in_one_step() -> None:
    policy, result = trial(WorldParams(ca_start=(15.0, 15.0)), "walk_SW")
    # x = y = 15 - t / sqrt(2) < 5 first at t = 15: both walls begin in that step.
    assert result.events == ((15, Event.WALL_TOUCH), (15, Event.WALL_TOUCH))
    assert policy.rewards == [(Event.WALL_TOUCH, Event.WALL_TOUCH)]
    assert result.wall_touches == 2
    # E_- is charged once per step in contact, however many walls: 14 + (1986 // 4 + 1).
    assert result.steps == 511
    assert result.energy_left == 0.0


@pytest.mark.parametrize(
    ("params", "action", "detect_step", "capture_step"),
    [
        # EA 200 away, out of sight. Walking east: within Vr = 140 after step 60, distance
        # 2 * radius = 10 after step 190 (touching), 9 after step 191: capture.
        (WorldParams(), "walk_E", 60, 191),
        # Running: 200 - 2t <= 140 at t = 30; 200 - 2t < 10 at t = 96.
        (WorldParams(), "run_E", 30, 96),
        # EA 100 * sqrt(2) = 141.42 away to the NE: within Vr after step 1 already (detect at
        # step 1 is a change, so it fires); 141.42 - 2t < 10 at t = 66.
        (WorldParams(ea_start=(250.0, 350.0)), "run_NE", 1, 66),
    ],
)
def test_trial_capture_of_a_static_ea_at_the_computed_step(
    params: WorldParams, action: str, detect_step: int, capture_step: int
) -> None:
    policy, result = trial(params, action)
    assert result.success
    assert result.steps == capture_step
    assert result.events == ((detect_step, Event.DETECT), (capture_step, Event.CAPTURE))
    assert policy.rewards == [(Event.DETECT,), (Event.CAPTURE,)]
    assert result.wall_touches == 0
    cost = params.e_walk if action.startswith("walk") else params.e_run
    assert result.energy_left == params.e_ca0 - capture_step * cost


def test_trial_capture_and_wall_touch_in_the_same_step() -> None:
    # Running SW (sqrt(2) per axis per step) so that after step 10 the CA is at x = 4.5 (into
    # the west wall) and 9.5 above an EA resting at x = 5 on that wall: 9.51 apart (capture);
    # after step 9 it was at x = 5.91, 10.96 apart.
    params = WorldParams(ca_start=(4.5 + 10 * S2, 109.5 + 10 * S2), ea_start=(5.0, 100.0))
    policy, result = trial(params, "run_SW")
    assert result.success
    assert result.steps == 10
    assert policy.rewards == [(Event.CAPTURE, Event.WALL_TOUCH)]
    assert result.wall_touches == 1
    assert result.energy_left == 2000.0 - 10 * 3.0 - 3.0  # E_- on the last step too
