"""The steppable trial (issue 13 part 1): driven with the actions a run_trial chose (same seed,
same policy), it plays the same trial float for float, for all three EAs, with the EA by its
strategy or by the caller; and it behaves as an environment needs (reset, errors, inputs)."""

from __future__ import annotations

import dataclasses
import random

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from sim_helpers import READINGS, Logged, configs, play

from sim import (
    NOTHING,
    STAY,
    TrialResult,
    TrialStepper,
    WorldParams,
    inputs_of,
    make_escape_strategy,
    run_trial,
)


def replay(params: WorldParams, task: str, seed: int, *, ea_by_caller: bool) -> None:
    policy = Logged(seed, stick=0.6)
    result = run_trial(params, policy, make_escape_strategy(task, params), random.Random(seed + 1),
                       record=True)
    traj = result.trajectory
    assert traj is not None
    selections = iter(c for c in policy.calls if c[0] == "select")
    stepper = TrialStepper(params, make_escape_strategy(task, params), random.Random(seed + 1))
    action = STAY
    for t in range(result.steps):
        if stepper.ca_must_select:
            _, inputs, action = next(selections)
            assert inputs == inputs_of(stepper.ca_inputs), t
        step = stepper.step(action, traj.ea_action[t] if ea_by_caller else None)
        assert (step.ca_action, step.ea_action) == (traj.ca_action[t], traj.ea_action[t]), t
        assert stepper.ca_position == (traj.ca_x[t + 1], traj.ca_y[t + 1]), t
        assert stepper.ea_position == (traj.ea_x[t + 1], traj.ea_y[t + 1]), t
        assert step.energy == traj.energy[t + 1], t
        assert (step.events, step.wall_touches) == (traj.events[t], traj.wall_touches[t]), t
        assert step.done == (t == result.steps - 1), t
    assert next(selections, None) is None
    assert stepper.result() == dataclasses.replace(result, trajectory=None)
    # And the segment loop (run_trial's default) ends where the stepper does.
    fast = play(params, task, seed, stick=0.6, segments=True)
    assert fast.result == stepper.result()
    assert fast.bodies[:2] == (stepper.ca_position, stepper.ea_position)


@pytest.mark.parametrize("task", ["static", "flee", "random"])
@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("ea_by_caller", [False, True])
def test_stepper_plays_run_trials_trial(task: str, seed: int, ea_by_caller: bool) -> None:
    params = WorldParams(ca_start=(150.0, 250.0), ea_start=(250.0, 250.0), e_ca0=900.0)
    replay(params, task, seed, ea_by_caller=ea_by_caller)


@pytest.mark.parametrize(("task", "reading"), READINGS[1:],
                         ids=[f"{t}-{next(iter(r.values()))}" for t, r in READINGS[1:]])
@pytest.mark.parametrize("layout", ["split", "walls8", "other_split_walls8", "other16"])
@pytest.mark.parametrize("ea_by_caller", [False, True])
def test_stepper_plays_every_reading(task: str, reading: dict[str, str], layout: str,
                                     ea_by_caller: bool) -> None:
    params = WorldParams(ca_start=(150.0, 250.0), ea_start=(250.0, 250.0), e_ca0=900.0,
                         sensor_layout=layout, **reading)  # type: ignore[arg-type]
    replay(params, task, 5, ea_by_caller=ea_by_caller)


@settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(params=configs(), task=st.sampled_from(["static", "flee", "random"]),
       seed=st.integers(0, 10**6), ea_by_caller=st.booleans())
def test_stepper_plays_run_trials_trial_any_config(
    params: WorldParams, task: str, seed: int, ea_by_caller: bool
) -> None:
    replay(params, task, seed, ea_by_caller=ea_by_caller)


def test_reset_plays_the_same_trial_again() -> None:
    params = WorldParams(e_ca0=300.0)
    stepper = TrialStepper(params, make_escape_strategy("random", params), random.Random(4))

    def play_out(trial: TrialStepper) -> TrialResult:
        moves = random.Random(9)
        while not trial.done:
            trial.step(moves.randrange(17))
        return trial.result()

    first = play_out(stepper)
    stepper.reset(ea_rng=random.Random(4))
    assert stepper.steps == 0 and stepper.energy == 300.0 and stepper.ca_must_select
    assert play_out(stepper) == first
    fresh = TrialStepper(params, make_escape_strategy("random", params), random.Random(4))
    assert play_out(fresh) == first


def test_inputs_and_selection_rule() -> None:
    params = WorldParams(hold_limit=3)  # CA and EA out of each other's sight
    stepper = TrialStepper(params, make_escape_strategy("flee", params), random.Random(0))
    assert stepper.ca_input_names == ("nothing",) and stepper.ea_input_names == ("nothing",)
    assert stepper.ca_inputs == stepper.ea_inputs == 1 << NOTHING
    assert not stepper.visible
    asked = []
    for _ in range(7):  # staying: inputs never change; asked at 1, 4, 7
        asked.append(stepper.ca_must_select)
        stepper.step(STAY)
    assert asked == [True, False, False, True, False, False, True]


def test_a_caller_played_ea_needs_no_strategy() -> None:
    params = WorldParams(ea_start=(250.0, 250.0), ca_start=(150.0, 250.0))
    stepper = TrialStepper(params)
    assert stepper.ea_must_select
    step = stepper.step(3, 3)  # both walk east
    assert step.ea_action == 3 and stepper.ea_position == (251.0, 250.0)
    with pytest.raises(ValueError, match="no EA strategy"):
        stepper.step(3)


def test_errors_name_the_problem() -> None:
    params = WorldParams(e_ca0=2.0)
    stepper = TrialStepper(params, make_escape_strategy("static", params), random.Random(0))
    with pytest.raises(ValueError, match="ca_action = 17"):
        stepper.step(17)
    stepper.step(STAY)
    assert stepper.step(STAY).done
    with pytest.raises(RuntimeError, match="reset"):
        stepper.step(STAY)
