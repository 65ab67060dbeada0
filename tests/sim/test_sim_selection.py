"""When agents select (docs/design.md §2): on a change of inputs, at the first step, and after
hold_limit unchanged steps (hold_limit = 0: never again); and the three EA strategies."""

from __future__ import annotations

import random
from collections import Counter
from typing import ClassVar

import pymunk
import pytest
from scipy.stats import chisquare
from sim_layouts import split_params

from sim import (
    ACTION_NAMES,
    N_ACTIONS,
    NOTHING,
    STATE_NAMES,
    STAY,
    Event,
    Gait,
    Sensor,
    World,
    WorldParams,
    inputs_of,
    make_escape_strategy,
    run_trial,
)
from sim.actions import move_action
from sim.escape import EscapeStrategy, Flee, RandomMoves, Static
from sim.sensing import other_state, wall_state


class CountingSpace(pymunk.Space):
    """A pymunk space that counts its steps, so a policy can tell which step asks it."""

    made: ClassVar[list[CountingSpace]] = []

    def __init__(self) -> None:
        super().__init__()
        self.steps = 0
        CountingSpace.made.append(self)

    def step(self, dt: float) -> None:
        self.steps += 1
        super().step(dt)


@pytest.fixture
def clock() -> list[CountingSpace]:
    CountingSpace.made = []
    return CountingSpace.made


def counted(params: WorldParams) -> World:
    """A world whose space counts its steps (``clock`` sees it)."""
    return World(params, space=CountingSpace())


def now(clock: list[CountingSpace]) -> int:
    """The step being played: select() is called before that step's space.step()."""
    return clock[-1].steps + 1


class Recorder:
    """A CA policy that always picks one action and records the step and inputs it was asked at."""

    def __init__(self, clock: list[CountingSpace], action: str) -> None:
        self.clock = clock
        self.action = ACTION_NAMES.index(action)
        self.asked: list[tuple[int, tuple[str, ...]]] = []

    def select(self, inputs: tuple[int, ...]) -> int:
        self.asked.append((now(self.clock), tuple(STATE_NAMES[i] for i in inputs)))
        return self.action

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


class Still:
    """A CA policy that always stays."""

    def select(self, inputs: tuple[int, ...]) -> int:
        return STAY

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


class StayingEA(EscapeStrategy):
    """An EA that looks at its inputs, always stays, and records the steps it was asked at."""

    def __init__(self, params: WorldParams, clock: list[CountingSpace]) -> None:
        super().__init__(params)
        self.clock = clock
        self.asked: list[int] = []

    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        self.asked.append(now(self.clock))
        return STAY


# CA in the middle, EA out of its sight: neither one's inputs ever change while both stay.
QUIET = split_params(ca_start=(250.0, 250.0), ea_start=(450.0, 450.0), e_ca0=120.0)


@pytest.mark.parametrize("hold", [1, 7, 50, 119, 120])
def test_unchanged_inputs_select_at_1_then_every_hold_limit_steps(
    clock: list[CountingSpace], hold: int
) -> None:
    params = split_params(**{**QUIET.__dict__, "hold_limit": hold})
    policy, ea = Recorder(clock, "stay"), StayingEA(params, clock)
    result = run_trial(params, policy, ea, random.Random(0), world=counted(params))
    assert result.steps == 120  # 120 steps of E_tired = 1
    expected = list(range(1, 121, hold))  # 1, N + 1, 2N + 1, ...
    assert [step for step, _ in policy.asked] == expected
    assert {inputs for _, inputs in policy.asked} == {("nothing",)}
    assert ea.asked == expected  # the EA holds by the same rule


def test_hold_limit_zero_selects_only_once(clock: list[CountingSpace]) -> None:
    params = split_params(**{**QUIET.__dict__, "hold_limit": 0, "e_ca0": 300.0})
    policy, ea = Recorder(clock, "stay"), StayingEA(params, clock)
    result = run_trial(params, policy, ea, random.Random(0), world=counted(params))
    assert result.steps == 300
    assert policy.asked == [(1, ("nothing",))]
    assert ea.asked == [1]


def test_a_change_of_inputs_selects_and_restarts_the_hold_count(
    clock: list[CountingSpace],
) -> None:
    # Walking east at a static EA 200 away (capture at 191, see test_sim_contacts): inputs
    # nothing until the EA is within Vr after step 60, far E until within 70 after step 130.
    policy = Recorder(clock, "walk_E")
    params = split_params(hold_limit=50)
    result = run_trial(params, policy, Static(params), random.Random(0), world=counted(params))
    assert result.success and result.steps == 191
    assert policy.asked == [
        (1, ("nothing",)),
        (51, ("nothing",)),  # hold limit
        (61, ("other_far_E",)),  # change: restarts the count
        (111, ("other_far_E",)),  # 61 + 50
        (131, ("other_near_E",)),  # change
        (181, ("other_near_E",)),  # 131 + 50
    ]


# ---- EA strategies ----

PARAMS = split_params()


def _flee_counts(params: WorldParams, inputs: tuple[int, ...], n: int) -> Counter[int]:
    flee, rng = Flee(params), random.Random(12345)
    return Counter(flee.select(inputs, rng) for _ in range(n))


@pytest.mark.parametrize("sector", range(8))
@pytest.mark.parametrize("near", [True, False])
def test_flee_picks_away_or_its_neighbours_by_the_weights(sector: int, near: bool) -> None:
    inputs = tuple(sorted({other_state(sector, near), wall_state(2, False)}))  # plus a wall
    counts = _flee_counts(PARAMS, inputs, 4000)
    away = (sector + 4) % 8
    straight, left, right = (
        move_action(Gait.WALK, away),
        move_action(Gait.WALK, (away - 1) % 8),
        move_action(Gait.WALK, (away + 1) % 8),
    )
    assert set(counts) == {straight, left, right}
    observed = [counts[straight], counts[left], counts[right]]
    # Weights 2:1:1. With uniform picks (1333 each) p would be ~1e-90.
    assert chisquare(observed, [2000, 1000, 1000]).pvalue > 1e-3


def test_flee_with_other_weights() -> None:
    w = split_params(flee_weights=(0.0, 1.0, 3.0))
    counts = _flee_counts(w, (other_state(6, True),), 4000)  # CA to the west: flee east
    assert set(counts) == {move_action(Gait.WALK, 1), move_action(Gait.WALK, 3)}  # NE, SE
    assert chisquare([counts[2], counts[4]], [1000, 3000]).pvalue > 1e-3
    only_straight = _flee_counts(
        split_params(flee_weights=(1.0, 0.0, 0.0)), (other_state(0, False),), 500
    )
    assert only_straight == Counter({move_action(Gait.WALK, 4): 500})  # CA north: flee south


@pytest.mark.parametrize(
    "inputs",
    [(NOTHING,), (wall_state(0, True),), (wall_state(1, False), wall_state(2, True))],
)
def test_flee_stays_when_the_ca_is_out_of_range(inputs: tuple[int, ...]) -> None:
    assert _flee_counts(PARAMS, inputs, 50) == Counter({STAY: 50})


def test_flee_in_a_trial_runs_to_just_beyond_vr_and_stays() -> None:
    params = split_params(ca_start=(150.0, 250.0), ea_start=(250.0, 250.0), e_ca0=300.0)
    policy = Still()
    result = run_trial(params, policy, Flee(params), random.Random(7), record=True)
    traj = result.trajectory
    assert traj is not None and result.steps == 300
    sensor = Sensor(params)
    for t in range(1, result.steps + 1):
        _, ea_mask, visible = sensor.sense(
            traj.ca_x[t - 1], traj.ca_y[t - 1], traj.ea_x[t - 1], traj.ea_y[t - 1]
        )
        action = traj.ea_action[t - 1]
        if visible:
            (seen,) = (s for s in inputs_of(ea_mask) if s < 16)
            away = (seen % 8 + 4) % 8
            assert action in {move_action(Gait.WALK, (away + k) % 8) for k in (-1, 0, 1)}
        else:
            assert action == STAY
    final = ((traj.ea_x[-1] - 150.0) ** 2 + (traj.ea_y[-1] - 250.0) ** 2) ** 0.5
    assert 140.0 < final <= 140.0 + params.flee_speed  # stopped the step after leaving Vr
    assert traj.ea_action[-1] == STAY


def test_static_never_moves() -> None:
    assert Static.uses_inputs is False
    rng = random.Random(0)
    assert {Static(PARAMS).select((i,), rng) for i in range(25)} == {STAY}

    class Wander:
        def __init__(self) -> None:
            self.rng = random.Random(3)

        def select(self, inputs: tuple[int, ...]) -> int:
            return self.rng.randrange(N_ACTIONS)

        def reward(self, events: tuple[Event, ...]) -> None:
            pass

    params = split_params(ca_start=(230.0, 250.0), ea_start=(250.0, 250.0), hold_limit=5)
    result = run_trial(params, Wander(), Static(params), random.Random(0), record=True)
    assert result.trajectory is not None
    assert set(result.trajectory.ea_x) == {250.0} and set(result.trajectory.ea_y) == {250.0}
    assert set(result.trajectory.ea_action) == {STAY}


def test_random_moves_picks_all_17_actions_uniformly() -> None:
    strategy, rng = RandomMoves(PARAMS), random.Random(99)
    counts = Counter(strategy.select((NOTHING,), rng) for _ in range(3400))
    assert set(counts) == set(range(N_ACTIONS))
    assert chisquare([counts[a] for a in range(N_ACTIONS)]).pvalue > 1e-3


def test_random_moves_in_a_trial_covers_all_17_actions() -> None:
    params = split_params(ca_start=(40.0, 40.0), ea_start=(400.0, 400.0), hold_limit=1, e_ca0=400.0)
    policy = Still()
    result = run_trial(params, policy, RandomMoves(params), random.Random(5), record=True)
    assert result.trajectory is not None
    assert set(result.trajectory.ea_action) == set(range(N_ACTIONS))


def test_make_escape_strategy_by_name() -> None:
    assert type(make_escape_strategy("static", PARAMS)) is Static
    assert type(make_escape_strategy("flee", PARAMS)) is Flee
    assert type(make_escape_strategy("random", PARAMS)) is RandomMoves
    with pytest.raises(ValueError, match=r"unknown EA strategy 'chase'.*static, flee, random"):
        make_escape_strategy("chase", PARAMS)
