"""Segment stepping (issue 17): the segment loop gives the step-by-step loop's results float for
float (steps, events, energy, positions, wall touches, and every policy / EA call with its
random draws in the same order) for all three EAs with each of their readings (flee_mode,
random_redraw) and every sensor layout; the planner's promise holds step by step (check mode,
and a pymunk-free replay); hand-computed segments."""

from __future__ import annotations

import dataclasses
import math
import random
from typing import Any

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from sim_helpers import READINGS, Outcome, configs, play
from sim_layouts import ALL, EXTRA

from sim import Event, RandomPolicy, WorldParams, make_escape_strategy
from sim.actions import velocity_table
from sim.kernel import SegmentCheckError, prepare
from sim.segments import MAX_SEGMENT, SegmentPlanner, energy_steps
from sim.sensing import SENSOR_LAYOUTS, Sensor, SensorLayout, split, walls8
from sim.trial import run_trial

SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])


# ---- a trial played three ways (sim_helpers.play: step by step, in segments, checked) ----


def assert_same_three_ways(params: WorldParams, task: str, seed: int, **kw: Any) -> Outcome:
    reference = play(params, task, seed, segments=False, **kw)
    fast = play(params, task, seed, segments=True, **kw)
    checked = play(params, task, seed, segments=True, check=True, **kw)
    assert fast.result == reference.result
    assert fast.calls == reference.calls
    assert fast.ea_calls == reference.ea_calls
    assert fast == reference
    assert checked == reference
    return reference


# ---- the planner by hand ----

P = WorldParams()  # arena 500, radius 5, Vr 140, near 70
PLAN = SegmentPlanner(P, split(P))


def plan(cx: float, cy: float, vc: tuple[float, float], ex: float, ey: float,
         ve: tuple[float, float] = (0.0, 0.0), limit: int = 10_000,
         energy: float = 1e6, cost: float = 1.0) -> int:
    return PLAN.plan(cx, cy, *vc, ex, ey, *ve, limit, energy, cost)


def test_planner_boundaries_of_round_1s_layout() -> None:
    # Wall lines at the radius (contact), near and Vr from each wall; circles at 2 * radius
    # (capture), near and Vr; 4 lines through the origin for the 8 sector edges.
    assert PLAN.lines == (5.0, 70.0, 140.0, 360.0, 430.0, 495.0)
    assert PLAN.radii == (10.0, 70.0, 140.0)
    assert PLAN.reach == 140.0
    assert len(PLAN.normals) == 4
    assert 1e-7 < PLAN.delta < 1e-5


def test_planner_boundaries_of_walls8() -> None:
    # Wall lines also at near and Vr times sqrt(1/2) (the diagonal rays); one ring, at Vr.
    planner = SegmentPlanner(P, walls8(P))
    s = math.sqrt(0.5)
    assert planner.lines == tuple(sorted({5.0, 70 * s, 70.0, 140 * s, 140.0,
                                          500 - 5.0, 500 - 70 * s, 430.0, 500 - 140 * s, 360.0}))
    assert planner.radii == (10.0, 140.0)
    assert len(planner.normals) == 4
    # Walking north from y = 300 towards the N wall: the NE/NW rays meet it within Vr once
    # 500 - y <= 140 * sqrt(1/2) = 98.99, i.e. after 101.01 steps: 101 are certain (the wall
    # N itself only at 360, 60 steps; but that is a line too: 59).
    assert planner.plan(250.0, 300.0, 0.0, 1.0, 450.0, 50.0, 0.0, 0.0, 10_000, 1e6, 1.0) == 59
    assert planner.plan(250.0, 362.0, 0.0, 1.0, 450.0, 50.0, 0.0, 0.0, 10_000, 1e6, 1.0) == 39


def test_planner_walking_east_at_a_static_ea() -> None:
    # 200 apart, out of sight: the EA comes within Vr after step 60 (test_sim_contacts), so
    # 59 steps are certain; the CA's own next line (x = 360) is 210 away.
    assert plan(150.0, 250.0, (1.0, 0.0), 350.0, 250.0) == 59
    assert plan(150.0, 250.0, (1.0, 0.0), 350.0, 250.0, limit=20) == 20
    # Running: within Vr after step 30.
    assert plan(150.0, 250.0, (2.0, 0.0), 350.0, 250.0) == 29


def test_planner_own_wall_lines() -> None:
    # Walking north from y = 300 (EA far away, out of sight, moving with it): y = 360 is the
    # next line, 60 away: 59 steps keep a margin.
    assert plan(250.0, 300.0, (0.0, 1.0), 450.0, 50.0, (0.0, 0.0)) == 59
    # At a line now: no segment (the inputs may flip either way within rounding).
    assert plan(250.0, 360.0, (0.0, 1.0), 450.0, 50.0) == 0
    assert plan(250.0, 360.0 + 1e-9, (0.0, -1.0), 450.0, 50.0) == 0
    # Moving along a line (no velocity across it) is fine: the coordinate does not change.
    assert plan(140.0, 250.0, (0.0, 0.5), 450.0, 450.0, limit=100) == 100


def test_planner_circles_and_sector_lines_inside_vr() -> None:
    # EA 100 to the east (far E). The CA walks north: the offset (100, 0) moves by (0, -1)
    # a step, towards the E/SE edge at 112.5°, 100 * sin(22.5°) = 38.27 away, crossed at
    # cos(22.5°) a step: 41.4 steps; it leaves Vr only at sqrt(140^2 - 100^2) = 97.98.
    assert plan(200.0, 250.0, (0.0, 1.0), 300.0, 250.0) == 41
    # Straight away along the sector's centre line: the Vr circle, 40 away.
    assert plan(200.0, 250.0, (-1.0, 0.0), 300.0, 250.0) == 39
    # Straight at the EA: the near circle, 30 away.
    assert plan(200.0, 250.0, (1.0, 0.0), 300.0, 250.0) == 29
    # Passing the EA 80 to its north, walking east from (200, 330): d = (100, -80), w =
    # (-1, 0). The closest approach (80) stays outside the near circle; Vr is left only
    # past it, at 100 + sqrt(140^2 - 80^2) = 214.9 steps; the sector edge at 157.5° comes
    # first: |side| = 100 cos 22.5° - 80 sin 22.5° = 61.78, closed at cos 22.5° a step: 66.87.
    assert plan(200.0, 330.0, (1.0, 0.0), 300.0, 250.0) == 66
    # Passing 60 south of the EA, inside the near circle (70): d = (100, -60), w = (-1, 0).
    # The near circle is met at 100 - sqrt(70^2 - 60^2) = 63.94 steps (before the sector edge
    # at 157.5°, 100 - 60 tan 22.5° = 75.1); the distance alone would promise only
    # |d| - 70 = 46.6.
    assert plan(200.0, 310.0, (1.0, 0.0), 300.0, 250.0) == 63
    # Exactly on a sector edge now: no segment.
    b = math.radians(22.5)
    assert plan(250.0, 250.0, (0.0, 1.0), 250.0 + 100 * math.sin(b), 250.0 + 100 * math.cos(b)) == 0


def test_planner_when_nothing_moves_the_limit_holds_even_on_a_boundary() -> None:
    # p + 0.0 == p: a body that does not move cannot change anything.
    assert plan(140.0, 250.0, (0.0, 0.0), 280.0, 250.0, limit=37) == 37


def test_planner_stops_before_the_energy_runs_out() -> None:
    assert plan(250.0, 250.0, (0.0, 0.0), 450.0, 450.0, energy=10.0, cost=1.0) == 7
    assert plan(250.0, 250.0, (0.0, 0.0), 450.0, 450.0, energy=3.0, cost=1.0) == 0


def test_energy_steps_by_hand() -> None:
    # 10 at 1 a step: steps 1..9 start with more than the cost; two kept as headroom.
    assert energy_steps(10.0, 1.0) == 7
    assert energy_steps(1.0, 3.0) == 0
    assert energy_steps(1e300, 1.0) == MAX_SEGMENT


@SETTINGS
@given(
    energy=st.one_of(st.floats(0.0, 1e7), st.integers(0, 10**6).map(float)),
    cost=st.one_of(st.floats(1e-3, 100.0), st.sampled_from([0.1, 0.3, 0.7, 1.0, 3.0])),
)
@example(energy=2000.0, cost=0.1)
@example(energy=1.0000000000000002, cost=1.0)
def test_energy_steps_every_step_starts_above_the_cost(energy: float, cost: float) -> None:
    n = energy_steps(energy, cost)
    e = energy
    for _ in range(n):
        assert e > cost
        e -= cost
    assert n >= min(MAX_SEGMENT, energy / cost - 5)  # and it is not much shorter than it can be


# ---- the planner's promise, replayed without pymunk, for every layout ----

coordinate = st.one_of(
    st.floats(5.0, 495.0),
    st.sampled_from([5.0, 70.0, 140.0, 360.0, 430.0, 495.0, 69.99999999999999, 140.00000000000003,
                     70 * math.sqrt(0.5), 140 * math.sqrt(0.5), 500 - 140 * math.sqrt(0.5)]),
)
velocity = st.one_of(
    st.sampled_from(velocity_table(1.0, 2.0) + velocity_table(0.25, 0.25)),
    st.tuples(st.floats(-4.9, 4.9), st.floats(-4.9, 4.9)),
    st.tuples(st.just(0.0), st.floats(-4.9, 4.9)),
)


@settings(SETTINGS, max_examples=400)
@given(
    layout=st.sampled_from(sorted(ALL)),
    vr=st.sampled_from([140.0, 60.0, 250.0, 33.3]),
    near_fraction=st.sampled_from([0.5, 1.0, 0.2, math.sqrt(0.5)]),
    ca=st.tuples(coordinate, coordinate),
    offset=st.one_of(
        st.tuples(st.floats(-300.0, 300.0), st.floats(-300.0, 300.0)),
        st.tuples(st.sampled_from([0.0, 70.0, -140.0, 35.0]), st.sampled_from([0.0, 10.0, -70.0])),
    ),
    vc=velocity,
    ve=velocity,
)
def test_planned_steps_change_nothing_replayed(
    layout: str, vr: float, near_fraction: float, ca: tuple[float, float],
    offset: tuple[float, float], vc: tuple[float, float], ve: tuple[float, float],
) -> None:
    params = WorldParams(vr=vr, near_fraction=near_fraction)
    (cx, cy), (ex, ey) = ca, (ca[0] + offset[0], ca[1] + offset[1])
    _replay(params, ALL[layout](params), cx, cy, vc, ex, ey, ve)


@settings(SETTINGS, max_examples=400)
@given(
    layout=st.sampled_from(sorted(ALL)),
    ring=st.integers(0, 3),
    steps=st.integers(1, 60),
    miss=st.one_of(st.floats(-1e-6, 1e-6), st.floats(-1e-3, 1e-3), st.just(0.0)),
    at=st.floats(0.0, 2 * math.pi),
    slant=st.one_of(st.floats(-math.pi / 2, math.pi / 2),
                    st.sampled_from([math.pi / 2 - 1e-3, -math.pi / 2 + 1e-6])),
    speed=st.floats(0.01, 3.0),
    vc=velocity,
)
def test_planned_steps_change_nothing_at_a_circle_s_edge(
    layout: str, ring: int, steps: int, miss: float, at: float, slant: float, speed: float,
    vc: tuple[float, float],
) -> None:
    """After ``steps`` steps the offset is ``miss`` outside a circle (a ring, Vr or the
    contact distance), coming in at ``slant`` to its normal (near ±90°: grazing, where the
    inner circle's root rounds worst): a plan of ``steps`` or more steps when the crossing
    comes just before them is caught, as is one that misses a graze."""
    params = WorldParams()
    lay = ALL[layout](params)
    radii = sorted({2 * params.radius, params.vr, *lay.other_distances})
    radius = radii[ring % len(radii)]
    nx, ny = math.cos(at), math.sin(at)  # the circle's outward normal there
    wx = -speed * (nx * math.cos(slant) - ny * math.sin(slant))
    wy = -speed * (nx * math.sin(slant) + ny * math.cos(slant))
    dx, dy = (radius + miss) * nx - steps * wx, (radius + miss) * ny - steps * wy
    cx, cy = 250.0 - dx / 2, 250.0 - dy / 2
    _replay(params, lay, cx, cy, vc, cx + dx, cy + dy, (vc[0] + wx, vc[1] + wy))


def _replay(params: WorldParams, lay: SensorLayout, cx: float, cy: float,
            vc: tuple[float, float], ex: float, ey: float, ve: tuple[float, float]) -> None:
    """Plan from here and play the planned steps as pymunk would (``p += v``): nothing the
    planner promised may change (inputs, visibility, wall contacts, the capture)."""
    sensor, planner = Sensor(params, lay), SegmentPlanner(params, lay)
    r, size = params.radius, params.arena_size

    def clear(x: float, y: float) -> bool:  # no wall contact: centre >= radius from each line
        return min(x, y, size - x, size - y) >= r

    if not (clear(cx, cy) and clear(ex, ey) and math.dist((cx, cy), (ex, ey)) >= 2 * r):
        return
    k = planner.plan(cx, cy, *vc, ex, ey, *ve, 1000, 1e9, 1.0)
    sensed = sensor.sense(cx, cy, ex, ey)
    for j in range(1, k + 1):
        cx, cy, ex, ey = cx + vc[0], cy + vc[1], ex + ve[0], ey + ve[1]  # as pymunk: p += v
        assert sensor.sense(cx, cy, ex, ey) == sensed, (j, k)
        assert clear(cx, cy) and clear(ex, ey), (j, k)
        assert math.dist((cx, cy), (ex, ey)) >= 2 * r, (j, k)  # touching is no contact


# ---- the declared sensing is round 1's sensing, bit for bit ----


class Round1Sensor:
    """Round 1's hand-written sensing (sim/sensing.py before the layouts), as an oracle."""

    def __init__(self, params: WorldParams) -> None:
        self.arena, self.vr, self.near = params.arena_size, params.vr, params.near
        self.vr2, self.near2 = params.vr * params.vr, params.near * params.near

    def walls(self, x: float, y: float) -> int:
        vr, near, arena, mask = self.vr, self.near, self.arena, 0
        if arena - y <= vr:
            mask |= 1 << 16 if arena - y <= near else 1 << 20
        if arena - x <= vr:
            mask |= 1 << 17 if arena - x <= near else 1 << 21
        if y <= vr:
            mask |= 1 << 18 if y <= near else 1 << 22
        if x <= vr:
            mask |= 1 << 19 if x <= near else 1 << 23
        return mask

    def sense(self, cx: float, cy: float, ex: float, ey: float) -> tuple[int, int, bool]:
        ca_mask, ea_mask = self.walls(cx, cy), self.walls(ex, ey)
        dx, dy = ex - cx, ey - cy
        d2 = dx * dx + dy * dy
        visible = d2 <= self.vr2
        if visible:
            sector = int((math.atan2(dx, dy) + math.pi / 8) // (math.pi / 4)) % 8
            far = 0 if d2 <= self.near2 else 8
            ca_mask |= 1 << (sector + far)
            ea_mask |= 1 << ((sector + 4) % 8 + far)
        return ca_mask or 1 << 24, ea_mask or 1 << 24, visible


edge = st.sampled_from([0.0, 5.0, 70.0, 140.0, 250.0, 360.0, 430.0, 495.0, 500.0])
near_edge = st.one_of(edge, edge.map(lambda v: math.nextafter(v, math.inf)),
                      edge.map(lambda v: math.nextafter(v, -math.inf)), st.floats(0.0, 500.0))


@settings(SETTINGS, max_examples=500)
@given(
    points=st.tuples(near_edge, near_edge, near_edge, near_edge),
    vr=st.sampled_from([140.0, 140.00000000000003, 60.0, 333.0]),
    near_fraction=st.sampled_from([0.5, 1.0, 0.3]),
)
def test_declared_sensing_equals_round_1s(
    points: tuple[float, float, float, float], vr: float, near_fraction: float
) -> None:
    params = WorldParams(sensor_layout="split", vr=vr, near_fraction=near_fraction)
    assert Sensor(params).sense(*points) == Round1Sensor(params).sense(*points)


def test_sector_edges_are_declared_where_the_sensing_puts_them() -> None:
    layout = split(P)
    assert [round(math.degrees(b), 9) for b in layout.sector_bearings()] == [
        -22.5, 22.5, 67.5, 112.5, 157.5, -157.5, -112.5, -67.5]


# ---- the segment loop against the step-by-step loop ----


@pytest.mark.parametrize("task", ["static", "flee", "random"])
@pytest.mark.parametrize("seed", range(3))
def test_default_world_same_trial_both_loops(task: str, seed: int) -> None:
    assert_same_three_ways(WorldParams(), task, seed, stick=0.6)


def with_layout(params: WorldParams, layout: str) -> tuple[WorldParams, SensorLayout | None]:
    """A registered layout is configured (``sim.sensor_layout``: the EA reads its inputs
    through it too); a test-only one is handed to the loop."""
    if layout in SENSOR_LAYOUTS:
        return dataclasses.replace(params, sensor_layout=layout), None
    return params, EXTRA[layout](params)


@pytest.mark.parametrize(("task", "reading"), READINGS,
                         ids=[f"{t}-{'-'.join(map(str, r.values())) or 'a'}" for t, r in READINGS])
@pytest.mark.parametrize("layout", sorted(ALL))
@pytest.mark.parametrize("seed", range(2))
def test_every_layout_and_reading_same_trial_both_loops(
    task: str, reading: dict[str, Any], layout: str, seed: int
) -> None:
    base = WorldParams(ca_start=(150.0, 250.0), ea_start=(250.0, 250.0), e_ca0=800.0, **reading)
    params, lay = with_layout(base, layout)
    assert_same_three_ways(params, task, 7 + seed, layout=lay, stick=0.5)


@pytest.mark.parametrize("layout", sorted(SENSOR_LAYOUTS))
@pytest.mark.parametrize("ea_start", [(350.0, 250.0), (480.0, 250.0), (450.0, 450.0)])
@pytest.mark.parametrize(("task", "reading"), READINGS[1:5],
                         ids=[f"{t}-{next(iter(r.values()))}" for t, r in READINGS[1:5]])
def test_calibration_readings_same_trial_both_loops(
    layout: str, ea_start: tuple[float, float], task: str, reading: dict[str, Any]
) -> None:
    # docs/calibration-plan.md's grid (flee speeds 0.25 and 1.0) at round 1's energy.
    for flee_speed in (0.25, 1.0):
        params = WorldParams(sensor_layout=layout, ea_start=ea_start, flee_speed=flee_speed,
                             **reading)
        assert_same_three_ways(params, task, 3, stick=0.3)


def test_segments_actually_skip_steps() -> None:
    calls = []

    class Counting(SegmentPlanner):
        def plan(self, *args: float) -> int:  # type: ignore[override]
            k = super().plan(*args)  # type: ignore[arg-type]
            calls.append(k)
            return k

    params = WorldParams()
    rules = dataclasses.replace(prepare(params), planner=Counting(params, split(params)))
    result = run_trial(params, RandomPolicy(random.Random(0)),
                       make_escape_strategy("static", params), random.Random(0), rules=rules)
    assert sum(calls) > 0.7 * result.steps  # most steps of a random walk are in segments


def test_check_mode_catches_a_planner_that_promises_too_much() -> None:
    class Liar(SegmentPlanner):
        def plan(self, *args: float) -> int:  # type: ignore[override]
            return int(args[8])  # the whole limit, whatever lies ahead

    params = WorldParams(hold_limit=50)
    rules = dataclasses.replace(prepare(params), planner=Liar(params, split(params)))

    class WalkEast:
        def select(self, inputs: tuple[int, ...]) -> int:
            return 3  # walk_E: the EA comes within Vr after step 60

        def reward(self, events: tuple[Event, ...]) -> None:
            pass

    with pytest.raises(SegmentCheckError, match="step 60 .*sensed"):
        run_trial(params, WalkEast(), make_escape_strategy("static", params),
                  random.Random(0), check_segments=True, rules=rules)


def test_record_uses_every_step() -> None:
    result = run_trial(WorldParams(e_ca0=300.0), RandomPolicy(random.Random(1)),
                       make_escape_strategy("random", WorldParams()), random.Random(2), record=True)
    assert result.trajectory is not None and len(result.trajectory.ca_x) == result.steps + 1


#: The configured layout (None), or now and then a test-only one handed to the loop.
extra_layout = st.sampled_from([None, None, None, *sorted(EXTRA)])


@SETTINGS  # the profile's count: 80 examples, 500 under CI=true (tests/conftest.py)
@given(params=configs(), task=st.sampled_from(["static", "flee", "random"]),
       extra=extra_layout, seed=st.integers(0, 10**6), stick=st.sampled_from([0.0, 0.5, 0.9]))
def test_any_config_same_trial_both_loops(
    params: WorldParams, task: str, extra: str | None, seed: int, stick: float
) -> None:
    layout = None if extra is None else EXTRA[extra](params)
    assert_same_three_ways(params, task, seed, layout=layout, stick=stick)
