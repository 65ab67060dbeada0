"""Energy charged exactly per docs/design.md §2 (stay E_tired, walk E_walk, run E_run, plus E_- per
step in contact with a wall after the step; never below 0), and the reward events: same-step events
in one reward() call, detect / lose sight only on a change of visibility, reward flags."""

from __future__ import annotations

import dataclasses
import random
from itertools import pairwise

import pytest

from sim import ACTION_NAMES, Event, TrialResult, WorldParams, make_escape_strategy, run_trial


class Script:
    """Plays a list of action names, one per select(); the last one repeats. With
    hold_limit = 1 the trial loop asks every step, so entry t - 1 is the action of step t."""

    def __init__(self, actions: list[str]) -> None:
        self.actions = [ACTION_NAMES.index(a) for a in actions]
        self.calls = 0
        self.rewards: list[tuple[Event, ...]] = []

    def select(self, inputs: tuple[int, ...]) -> int:
        action = self.actions[min(self.calls, len(self.actions) - 1)]
        self.calls += 1
        return action

    def reward(self, events: tuple[Event, ...]) -> None:
        self.rewards.append(events)


def play(params: WorldParams, actions: list[str]) -> tuple[Script, TrialResult]:
    policy = Script(actions)
    params = dataclasses.replace(params, hold_limit=1)
    result = run_trial(
        params, policy, make_escape_strategy("static", params), random.Random(0), record=True
    )
    return policy, result


def costs(result: TrialResult) -> list[float]:
    assert result.trajectory is not None
    return [a - b for a, b in pairwise(result.trajectory.energy)]


# Costs that are exact in binary and tell the four apart.
CHEAP = WorldParams(
    e_ca0=100.0, e_tired=0.5, e_walk=1.25, e_run=3.5, e_wall=2.0, ca_start=(20.0, 250.0)
)


def test_energy_of_a_scripted_trial_step_by_step() -> None:
    script = ["stay"] * 4 + ["walk_W"] * 3 + ["run_W"] * 9 + ["stay"] * 2 + ["walk_E"]
    policy, result = play(CHEAP, script)
    # x: 20 (stays 1-4), 19 18 17 (walks 5-7), 15 13 11 9 7 5 (runs 8-13, 5 = touching),
    # 3 (step 14: contact begins) and pressed at 3 for steps 15-16 (E_run + E_- = 5.5).
    # Step 17 stays: the overlap is pushed out to x = 5, the contact ends: no E_-.
    # Energy 100 - 2 - 3.75 - 21 - 16.5 - 1 = 55.75; walking east 44 * 1.25 = 55 leaves 0.75,
    # charged on the last step (63) so that the energy ends at exactly 0.
    assert costs(result) == (
        [0.5] * 4 + [1.25] * 3 + [3.5] * 6 + [5.5] * 3 + [0.5] * 2 + [1.25] * 44 + [0.75]
    )
    assert result.steps == 63
    assert result.energy_left == 0.0
    assert not result.success
    assert result.events == ((14, Event.WALL_TOUCH),)
    assert result.wall_touches == 1
    assert policy.calls == 63
    assert min(result.trajectory.energy) == 0.0


def test_energy_pressed_into_a_wall_until_empty() -> None:
    _, result = play(CHEAP, ["stay"] * 4 + ["walk_W"] * 3 + ["run_W"])
    # As above to step 13 (73.25 left); from step 14 every step costs 5.5: 13 of them leave
    # 1.75, charged on step 27.
    assert costs(result) == [0.5] * 4 + [1.25] * 3 + [3.5] * 6 + [5.5] * 13 + [1.75]
    assert result.steps == 27
    assert result.energy_left == 0.0


def test_e_wall_zero_charges_nothing_extra_but_still_counts_the_touch() -> None:
    params = dataclasses.replace(CHEAP, e_wall=0.0, e_ca0=30.0)
    _, result = play(params, ["run_W"])
    # x = 20 - 2t < 5 from step 8; 8 * 3.5 = 28, the 2 left go on step 9.
    assert costs(result) == [3.5] * 8 + [2.0]
    assert result.events == ((8, Event.WALL_TOUCH),)
    assert result.wall_touches == 1


@pytest.mark.parametrize(
    ("e_ca0", "success", "steps", "last_cost"),
    [
        (11.0, True, 11, 1.0),  # energy reaches 0 in the capture step: still a success
        (10.5, True, 11, 0.5),  # the capture step is charged what is left
        (10.0, False, 10, 1.0),  # empty one step before contact: failure, no capture
    ],
)
def test_capture_on_the_step_the_energy_runs_out(
    e_ca0: float, success: bool, steps: int, last_cost: float
) -> None:
    # Gap 10 at 1 per step: capture at step 11 (see test_sim_contacts).
    params = WorldParams(ca_start=(150.0, 250.0), ea_start=(170.0, 250.0), e_ca0=e_ca0)
    _, result = play(params, ["walk_E"])
    assert result.success is success
    assert result.steps == steps
    assert result.energy_left == 0.0
    assert costs(result) == [1.0] * (steps - 1) + [last_cost]
    assert result.events == (((11, Event.CAPTURE),) if success else ())


# ---- events ----


def test_same_step_capture_and_detect_in_one_reward_call() -> None:
    # Vr = 10 = 2 * radius: the EA comes within Vr (distance <= 10) and is captured
    # (distance < 10) in the same step: 21 - 2t = 11 after step 5, 9 after step 6.
    params = WorldParams(ca_start=(150.0, 250.0), ea_start=(171.0, 250.0), vr=10.0)
    policy, result = play(params, ["run_E"])
    assert policy.rewards == [(Event.CAPTURE, Event.DETECT)]  # one call, in Event order
    assert result.events == ((6, Event.CAPTURE), (6, Event.DETECT))
    assert result.success and result.steps == 6


def test_same_step_wall_touch_and_lose_sight_in_one_reward_call() -> None:
    # CA walks west from x = 10, away from the EA at x = 144.5: after step 5 distance 139.5
    # (x = 5, touching the wall), after step 6 distance 140.5 and overlapping the wall.
    params = WorldParams(ca_start=(10.0, 250.0), ea_start=(144.5, 250.0), e_ca0=20.0)
    policy, result = play(params, ["walk_W"])
    assert policy.rewards == [(Event.WALL_TOUCH, Event.LOSE_SIGHT)]
    assert result.events == ((6, Event.WALL_TOUCH), (6, Event.LOSE_SIGHT))


def test_no_detect_at_step_1_when_the_ea_starts_within_vr() -> None:
    params = WorldParams(ca_start=(150.0, 250.0), ea_start=(250.0, 250.0), e_ca0=30.0)
    policy, result = play(params, ["stay"])
    assert result.events == ()
    assert policy.rewards == []
    assert result.steps == 30 and not result.success


# EA 100 to the west. Walk east: 100 + t > 140 first after step 41 (lose sight); turn at
# step 51 (distance 150): 150 - k <= 140 at k = 10, i.e. step 60 (detect); 140 - k < 10 at
# k = 131, i.e. step 191 (capture).
AWAY_AND_BACK = (
    WorldParams(ca_start=(300.0, 250.0), ea_start=(200.0, 250.0)),
    ["walk_E"] * 50 + ["walk_W"],
)
AWAY_AND_BACK_EVENTS = ((41, Event.LOSE_SIGHT), (60, Event.DETECT), (191, Event.CAPTURE))
# Into the west wall while losing sight of the EA; then pressed there until the energy is gone.
WALL_AND_LOSE = (WorldParams(ca_start=(10.0, 250.0), ea_start=(144.5, 250.0)), ["walk_W"])
WALL_AND_LOSE_EVENTS = ((6, Event.WALL_TOUCH), (6, Event.LOSE_SIGHT))


def test_lose_sight_then_detect_again_then_capture() -> None:
    policy, result = play(*AWAY_AND_BACK)
    assert result.events == AWAY_AND_BACK_EVENTS
    assert policy.rewards == [(Event.LOSE_SIGHT,), (Event.DETECT,), (Event.CAPTURE,)]
    assert result.success and result.steps == 191
    assert result.positive_rewards == 2 and result.negative_rewards == 1


FLAGS = {
    Event.CAPTURE: "reward_capture",
    Event.DETECT: "reward_detect",
    Event.WALL_TOUCH: "reward_wall_touch",
    Event.LOSE_SIGHT: "reward_lose_sight",
}


@pytest.mark.parametrize("event", list(Event))
@pytest.mark.parametrize(
    ("scene", "events_on"),
    [(AWAY_AND_BACK, AWAY_AND_BACK_EVENTS), (WALL_AND_LOSE, WALL_AND_LOSE_EVENTS)],
    ids=["away_and_back", "wall_and_lose"],
)
def test_a_reward_flag_off_suppresses_exactly_that_event(
    event: Event,
    scene: tuple[WorldParams, list[str]],
    events_on: tuple[tuple[int, Event], ...],
) -> None:
    params, script = scene
    _, on = play(params, script)
    assert on.events == events_on
    policy, off = play(dataclasses.replace(params, **{FLAGS[event]: False}), script)
    assert off.events == tuple(e for e in events_on if e[1] is not event)
    assert [e for call in policy.rewards for e in call] == [e for _, e in off.events]
    # Everything else is unchanged: capture still ends the trial as a success, touches count.
    assert off.success == on.success
    assert off.steps == on.steps
    assert off.energy_left == on.energy_left
    assert off.wall_touches == on.wall_touches
    assert off.trajectory is not None and on.trajectory is not None
    assert off.trajectory.ca_x == on.trajectory.ca_x
    assert off.trajectory.energy == on.trajectory.energy


def test_all_reward_flags_off_no_reward_calls_but_capture_still_succeeds() -> None:
    params, script = AWAY_AND_BACK
    params = dataclasses.replace(params, **dict.fromkeys(FLAGS.values(), False))
    policy, result = play(params, script)
    assert policy.rewards == []
    assert result.events == ()
    assert result.success and result.steps == 191
