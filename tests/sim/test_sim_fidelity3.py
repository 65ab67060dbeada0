"""Issue 26's readings (docs/reconstruction.md, "Readings", round 3): the ``other16`` layout,
the fleeing EA's ``roulette``, the reward triggers (``detect_trigger``, ``wall_touch_trigger``),
``run_speed`` 3, the random EA's speeds and actions, and the trial's ``first_seen``. That the
segment loop plays each the same as the step-by-step loop: tests/sim/test_sim_segments.py."""

from __future__ import annotations

import math
import random
from collections import Counter

import pytest
from scipy.stats import chisquare

from sim import N_ACTIONS, STAY, Event, Sensor, WorldParams, layout_of, run_trial
from sim.actions import Gait, action_gait, move_action
from sim.escape import Flee, RandomMoves, all17_weights, away_direction, roulette_strengths
from sim.sensing import BEARINGS16
from sim.trial import TrialResult

O16 = WorldParams(sensor_layout="other16")


class Still:
    def select(self, inputs: tuple[int, ...]) -> int:
        return STAY

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


class Fixed(Still):
    def __init__(self, action: int) -> None:
        self.action = action

    def select(self, inputs: tuple[int, ...]) -> int:
        return self.action


# ---- other16 ----


@pytest.mark.parametrize("sector", range(16))
def test_other16_senses_16_bearings_without_near_far(sector: int) -> None:
    names = layout_of(O16).state_names
    sensor = Sensor(O16)
    b = math.radians(22.5 * sector)
    for distance in (20.0, 100.0, 139.9):
        ca, ea, visible = sensor.sense(250.0, 250.0, 250.0 + distance * math.sin(b),
                                       250.0 + distance * math.cos(b))
        # (walls, if any, are bits 16..23)
        assert visible and ca & 0xFFFF == 1 << names.index(f"other_{BEARINGS16[sector]}")
        opposite = f"other_{BEARINGS16[(sector + 8) % 16]}"
        assert ea & 0xFFFF == 1 << names.index(opposite)
    # a boundary bearing (11.25° clockwise of the centre) belongs to the sector clockwise of it
    edge = math.radians(22.5 * sector + 11.25)
    ca, _, _ = sensor.sense(250.0, 250.0, 250.0 + 100.0 * math.sin(edge),
                            250.0 + 100.0 * math.cos(edge))
    # (the float bearing decides which; one input either way)
    assert ca & 0xFFFF in (1 << (sector + 1) % 16, 1 << sector)


def test_other16_walls_are_splits() -> None:
    split = WorldParams()
    for x, y in ((10.0, 250.0), (100.0, 480.0), (250.0, 250.0), (60.0, 60.0)):
        assert Sensor(O16).walls(x, y) == Sensor(split).walls(x, y)


def test_away_direction_is_the_nearest_move_away() -> None:
    assert [away_direction(s, 8) for s in range(8)] == [4, 5, 6, 7, 0, 1, 2, 3]
    # 16 bearings: an axis or diagonal bearing flees straight opposite; a bearing halfway
    # between two moves takes the one clockwise of the opposite.
    assert [away_direction(s, 16) for s in range(16)] == [
        4, 5, 5, 6, 6, 7, 7, 0, 0, 1, 1, 2, 2, 3, 3, 4]


def test_flee_away3_with_other16() -> None:
    params = WorldParams(sensor_layout="other16", flee_weights=(1.0, 0.0, 0.0))
    flee, rng = Flee(params), random.Random(0)
    for s in range(16):
        ea_sees = s  # the EA sees the CA in sector s
        assert flee.select((ea_sees,), rng) == move_action(Gait.WALK, away_direction(s, 16))
    assert flee.select((16,), rng) == STAY and flee.select((24,), rng) == STAY


# ---- roulette ----


def test_roulette_strengths_table() -> None:
    for layout in ("split", "walls8", "other_split_walls8", "other16"):
        params = WorldParams(sensor_layout=layout, flee_mode="roulette")
        lay, rows = layout_of(params), roulette_strengths(params)
        assert len(rows) == 25 and all(len(r) == N_ACTIONS for r in rows)
        for i, name in enumerate(lay.state_names):
            if name == "nothing":
                assert rows[i] == (1.0,) + (0.0,) * 16
            else:
                assert math.isclose(sum(rows[i]), 17.0), name
    rows = roulette_strengths(WorldParams(flee_mode="roulette"))
    assert rows[0] == all17_weights(4)  # other_near_N: the CA to the north, flee south
    assert rows[17] == all17_weights(6)  # wall_near_E: away from it is west
    w8 = roulette_strengths(WorldParams(sensor_layout="walls8"))
    assert w8[8 + 1] == all17_weights(5)  # wall_near_NE: away is SW


def test_roulette_picks_over_every_current_input() -> None:
    params = WorldParams(sensor_layout="split", flee_mode="roulette")
    flee, rng, n = Flee(params), random.Random(5), 34000
    inputs = (2, 21)  # other_near_E (flee W) and wall_far_E (away: W too), and ...
    counts = Counter(flee.select(inputs, rng) for _ in range(n))
    w = [a + b for a, b in zip(all17_weights(6), all17_weights(6), strict=True)]
    keep = [a for a in range(N_ACTIONS) if w[a] > 0]
    assert set(counts) == set(keep)
    assert chisquare([counts[a] for a in keep], [w[a] / sum(w) * n for a in keep]).pvalue > 1e-3
    # a wall beside the flight changes the mix: other_near_E (W) with wall_near_W (away: E)
    mixed = Counter(flee.select((2, 19), rng) for _ in range(n))
    assert mixed[move_action(Gait.WALK, 2)] > 0  # towards the CA: the wall pushes it back
    # the CA not sensed: stay, walls or not
    assert flee.select((16,), rng) == STAY and flee.select((24,), rng) == STAY


def test_roulette_in_a_trial_walks_and_runs() -> None:
    params = WorldParams(ca_start=(150.0, 250.0), ea_start=(250.0, 250.0), e_ca0=400.0,
                         flee_mode="roulette", flee_speed=0.5, hold_limit=3)
    result = run_trial(params, Still(), Flee(params), random.Random(2), record=True)
    traj = result.trajectory
    assert traj is not None
    gaits = Counter(action_gait(a) for a in traj.ea_action)
    assert gaits[Gait.WALK] and gaits[Gait.RUN]
    with pytest.raises(ValueError, match="roulette.*2 \\* flee_speed"):
        WorldParams(flee_mode="roulette", flee_speed=2.5)


# ---- reward triggers ----


def detects(result: TrialResult) -> list[int]:
    return [t for t, e in result.events if e is Event.DETECT]


def test_detect_on_entering_vr_against_first_sight() -> None:
    # A random EA right at the edge of Vr comes and goes: 'enter' rewards every coming.
    base = dict(ca_start=(150.0, 250.0), ea_start=(291.0, 250.0), e_ca0=3000.0)
    enter = run_trial(WorldParams(**base), Still(), RandomMoves(WorldParams(**base)),
                      random.Random(1))
    first = run_trial(WorldParams(**base, detect_trigger="first"), Still(),
                      RandomMoves(WorldParams(**base)), random.Random(1))
    assert enter.steps == first.steps  # the CA stays: the trials are the same
    assert len(detects(enter)) > 1
    assert detects(first) == detects(enter)[:1] == [first.first_seen]
    assert first.first_seen == enter.first_seen > 0


def test_first_seen_whatever_the_rewards() -> None:
    params = WorldParams(reward_detect=False)
    result = run_trial(params, Fixed(move_action(Gait.WALK, 2)),
                       Flee(params), random.Random(0))
    assert not detects(result) and result.first_seen == 60  # 350 - (150 + 60) = Vr: within
    near = WorldParams(ea_start=(250.0, 250.0))
    assert run_trial(near, Still(), Flee(near), random.Random(0)).first_seen == 0


def test_wall_touch_per_step_against_contact_begin() -> None:
    base = dict(ca_start=(20.0, 250.0), e_ca0=120.0)
    west = move_action(Gait.WALK, 6)  # into the west wall and kept pressed against it
    begin = run_trial(WorldParams(**base), Fixed(west), Flee(WorldParams()), random.Random(0))
    each = run_trial(WorldParams(**base, wall_touch_trigger="per_step"), Fixed(west),
                     Flee(WorldParams()), random.Random(0))
    touches = [t for t, e in begin.events if e is Event.WALL_TOUCH]
    per_step = [t for t, e in each.events if e is Event.WALL_TOUCH]
    assert begin.wall_touches == each.wall_touches == len(touches) == 1
    assert per_step[0] == touches[0] and per_step == list(range(touches[0], each.steps + 1))
    assert each.steps == begin.steps
    off = run_trial(WorldParams(**base, wall_touch_trigger="per_step", reward_wall_touch=False),
                    Fixed(west), Flee(WorldParams()), random.Random(0))
    assert not [e for _, e in off.events if e is Event.WALL_TOUCH]


# ---- run_speed 3, the random EA's speeds and actions ----


def test_run_speed_3_is_allowed_and_runs_3_units() -> None:
    params = WorldParams(run_speed=3.0, e_ca0=30.0)
    result = run_trial(params, Fixed(move_action(Gait.RUN, 2)), Flee(params), random.Random(0),
                       record=True)
    traj = result.trajectory
    assert traj is not None and math.isclose(traj.ca_x[1] - traj.ca_x[0], 3.0)
    with pytest.raises(ValueError, match="run_speed"):
        WorldParams(run_speed=5.0)  # not below the radius


def test_random_ea_speeds_and_actions() -> None:
    flee_speeds = RandomMoves(WorldParams(random_speed="flee", flee_speed=0.25)).velocity_table
    assert flee_speeds[move_action(Gait.WALK, 0)] == (0.0, 0.25)
    assert flee_speeds[move_action(Gait.RUN, 0)] == (0.0, 0.5)
    assert RandomMoves(WorldParams()).velocity_table[move_action(Gait.RUN, 0)] == (0.0, 2.0)
    walk9, rng = RandomMoves(WorldParams(random_actions="walk9")), random.Random(3)
    counts = Counter(walk9.select((24,), rng) for _ in range(9000))
    assert set(counts) == set(range(9))  # stay and the 8 walks, never a run
    assert chisquare([counts[a] for a in range(9)]).pvalue > 1e-3
    with pytest.raises(ValueError, match="random_speed"):
        WorldParams(random_speed="flee", flee_speed=3.0)
    with pytest.raises(ValueError, match="random_actions"):
        WorldParams(random_actions="run8")
