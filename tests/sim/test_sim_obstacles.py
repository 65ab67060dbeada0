"""Obstacles and random starts (issue 27): validation in one line naming the obstacle; the wall
readings by rays equal the layouts' own on the bare arena and pymunk's ray casts at obstacles;
over random layouts the segment loop (and its check mode) plays the step-by-step oracle's trial
float for float; no body overlaps an obstacle deeper than one step's travel."""

from __future__ import annotations

import dataclasses
import math
import random
from typing import Any

import pymunk
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from oracle import PlainTrial
from sim_helpers import Logged

from sim import SENSOR_LAYOUTS, RandomPolicy, WorldParams, make_escape_strategy, run_trial
from sim.obstacles import Obstacle, nearest_point, parse_obstacle
from sim.sensing import ObstacleSensor, Sensor, inputs_of
from sim.starts import draw_starts, trial_starts
from sim.world import World

SETTINGS = settings(deadline=None, suppress_health_check=[HealthCheck.too_slow])

ROOMS: list[dict[str, Any]] = [
    {"kind": "segment", "points": [[250, 0], [250, 200]], "thickness": 6},
    {"kind": "segment", "points": [[250, 300], [250, 500]], "thickness": 6},
    {"kind": "segment", "points": [[0, 250], [100, 250]], "thickness": 6},
    {"kind": "segment", "points": [[400, 250], [500, 250]], "thickness": 6},
    {"kind": "polygon", "points": [[200, 380], [230, 380], [215, 420]]},
]


# ---- validation --------------------------------------------------------------------------


@pytest.mark.parametrize(("table", "words"), [
    ({"kind": "polygon", "points": [[0, 0], [10, 10], [20, 20]]}, "not the corners"),
    ({"kind": "polygon", "points": [[0, 0], [10, 0]]}, "at least 3"),
    ({"kind": "polygon", "points": [[0, 0], [40, 0], [10, 10], [0, 40]]}, "not the corners"),
    ({"kind": "polygon", "points": [[0, 0], [40, 40], [40, 0], [0, 40]]}, "not the corners"),
    ({"kind": "segment", "points": [[5, 5], [5, 5]], "thickness": 2}, "needs length"),
    ({"kind": "segment", "points": [[5, 5], [50, 5]], "thickness": 0}, "thickness"),
    ({"kind": "segment", "points": [[5, 5], [50, 5]]}, "thickness"),
    ({"kind": "polygon", "points": [[400, 400], [600, 400], [500, 450]]}, "outside the arena"),
    ({"kind": "segment", "points": [[10, 1], [60, 1]], "thickness": 4}, "outside the arena"),
    ({"kind": "polygon", "points": [[140, 240], [160, 240], [150, 260]]}, "covers sim.ca_start"),
    ({"kind": "segment", "points": [[340, 256], [360, 256]], "thickness": 6},
     "covers sim.ea_start"),
    ({"kind": "circle", "points": [[1, 1]]}, "kind"),
    ({"kind": "polygon", "points": [[10, 10], [40, 10], [20, 30]], "colour": 1}, "unknown keys"),
])
def test_a_bad_obstacle_is_refused_in_one_line_naming_it(table: dict[str, Any],
                                                         words: str) -> None:
    good = {"kind": "polygon", "points": [[10, 10], [40, 10], [20, 30]]}
    with pytest.raises(ValueError) as caught:
        WorldParams(obstacles=[good, table])
    message = str(caught.value)
    assert "\n" not in message and words in message
    assert message.startswith("sim.obstacles[1]")
    assert table["kind"] not in OBSTACLE_KINDS or f"({table['kind']})" in message


OBSTACLE_KINDS = ("polygon", "segment")


def test_random_starts_do_not_check_the_fixed_ones_and_stay_clear() -> None:
    cover = [{"kind": "polygon", "points": [[100, 200], [200, 200], [200, 300], [100, 300]]}]
    with pytest.raises(ValueError, match="covers sim.ca_start"):
        WorldParams(obstacles=cover)
    params = WorldParams(obstacles=cover, starts="random", start_distance=150.0)
    for trial in range(1, 30):
        ca, ea = trial_starts(params, 7, trial)
        assert math.dist(ca, ea) >= 150.0
        for at in (ca, ea):
            assert nearest_point(params.obstacles[0].vertices, *at)[0] > params.radius
            assert not (100 <= at[0] <= 200 and 200 <= at[1] <= 300)
    assert trial_starts(params, 7, 3) == trial_starts(params, 7, 3) != trial_starts(params, 7, 4)
    with pytest.raises(ValueError, match="start_distance"):
        # A strip 20 high along the north wall: no two centres 499 apart fit in it.
        block = [{"kind": "polygon", "points": [[0, 0], [500, 0], [500, 480], [0, 480]]}]
        draw_starts(WorldParams(obstacles=block, starts="random", start_distance=499.0),
                    random_generator())


def random_generator() -> Any:
    import numpy as np

    return np.random.default_rng(0)


def test_an_obstacle_round_trips_through_its_table() -> None:
    for table in ROOMS:
        obstacle = parse_obstacle("x", table)
        assert parse_obstacle("x", obstacle.to_table()) == obstacle
    assert Obstacle("segment", ((0.0, 0.0), (10.0, 0.0)), 2.0).vertices == (
        (0.0, -1.0), (10.0, -1.0), (10.0, 1.0), (0.0, 1.0))


# ---- the readings -------------------------------------------------------------------------


@settings(SETTINGS, max_examples=60)
@given(layout=st.sampled_from(sorted(SENSOR_LAYOUTS)),
       x=st.one_of(st.floats(5, 495), st.sampled_from([70.0, 140.0, 430.0, 360.0,
                                                       70 * math.sqrt(0.5), 49.49747468305833])),
       y=st.one_of(st.floats(5, 495), st.sampled_from([70.0, 140.0, 430.0, 5.0])))
def test_the_rays_read_the_bare_arena_as_the_layout_does(layout: str, x: float,
                                                         y: float) -> None:
    params = WorldParams(sensor_layout=layout)
    assert ObstacleSensor(params).ray_walls(x, y) == Sensor(params).walls(x, y)


@st.composite
def obstacle_tables(draw: st.DrawFn) -> dict[str, Any]:
    """A triangle, a quadrilateral or a thick segment somewhere in the arena."""
    cx, cy = draw(st.floats(30, 470)), draw(st.floats(30, 470))
    if draw(st.booleans()):
        n = draw(st.integers(3, 4))
        size = draw(st.floats(5, 80))
        turn = draw(st.floats(0, 2 * math.pi))
        points = [[cx + size * math.cos(turn + 2 * math.pi * i / n),
                   cy + size * math.sin(turn + 2 * math.pi * i / n)] for i in range(n)]
        return {"kind": "polygon", "points": points}
    length, turn = draw(st.floats(10, 200)), draw(st.floats(0, math.pi))
    dx, dy = length / 2 * math.cos(turn), length / 2 * math.sin(turn)
    return {"kind": "segment", "points": [[cx - dx, cy - dy], [cx + dx, cy + dy]],
            "thickness": draw(st.floats(1, 20))}


def layout_world(tables: list[dict[str, Any]], **keys: Any) -> WorldParams:
    """The world of ``tables`` with random starts (an invalid or full layout: not an example)."""
    try:
        params = WorldParams(obstacles=tables, starts="random", **keys)
        trial_starts(params, 0, 1)  # there is room to start
    except ValueError:
        assume(False)
        raise
    return params


#: A coordinate inside the arena; often on a line of the field's grid (every 25 units), where
#: a point's cell and a box's cells meet.
COORDINATE = st.one_of(st.floats(1, 499), st.integers(1, 19).map(lambda k: 25.0 * k))


@settings(SETTINGS, max_examples=40)
@given(tables=st.lists(obstacle_tables(), min_size=1, max_size=4),
       layout=st.sampled_from(sorted(SENSOR_LAYOUTS)),
       points=st.lists(st.tuples(COORDINATE, COORDINATE), min_size=5, max_size=5))
def test_obstacle_readings_are_pymunk_s_ray_casts(tables: list[dict[str, Any]], layout: str,
                                                  points: list[tuple[float, float]]) -> None:
    """Each ray D long meets an obstacle (pymunk's segment query) exactly when the field's
    band along it is within D."""
    params = layout_world(tables, sensor_layout=layout)
    world = World(params, starts=((-100.0, -100.0), (-200.0, -200.0)))  # bodies out of the way
    shapes = set(world.walls[4:])
    field = ObstacleSensor(params).field
    for x, y in points:
        if any(nearest_point(o.vertices, x, y)[0] < 1e-6 or _inside(o, x, y)
               for o in params.obstacles):
            continue
        bands = field.bands(x, y)
        for r, d in enumerate(field.rays):
            ux, uy = math.sin(math.radians(45 * d)), math.cos(math.radians(45 * d))
            for band, reach in enumerate(field.distances):
                hits = world.space.segment_query((x, y), (x + reach * ux, y + reach * uy), 0.0,
                                                 pymunk.ShapeFilter())
                met = any(h.shape in shapes for h in hits)
                assert met == (bands[r] <= band), (x, y, d, reach)


def _inside(obstacle: Obstacle, x: float, y: float) -> bool:
    vs = obstacle.vertices
    return all((b[0] - a[0]) * (y - a[1]) - (b[1] - a[1]) * (x - a[0]) >= 0
               for a, b in zip(vs, (*vs[1:], vs[0]), strict=True))


# ---- the segment loop against the oracle ----------------------------------------------------


def oracle_trial(params: WorldParams, task: str, seed: int, starts: Any,
                 stick: float) -> tuple[Any, list[Any], tuple[Any, ...]]:
    """The step-by-step oracle (pymunk's API, every step plain) with ``Logged``'s choices."""
    policy = Logged(seed, stick)
    plain = PlainTrial(params, make_escape_strategy(task, params), random.Random(seed + 1),
                       starts=starts)
    action = 0
    while not plain.done:
        if plain.ca_must_select:
            action = policy.select(inputs_of(plain.ca_inputs))
        step = plain.step(action)
        if step.events:
            policy.reward(step.events)
    return plain.result(), policy.calls, (plain.ca_position, plain.ea_position)


def kernel_trial(params: WorldParams, task: str, seed: int, starts: Any, stick: float,
                 check: bool) -> tuple[Any, list[Any], tuple[Any, ...]]:
    policy = Logged(seed, stick)
    world = World(params, starts=starts)
    result = run_trial(params, policy, make_escape_strategy(task, params),
                       random.Random(seed + 1), world=world, check_segments=check)
    return (dataclasses.replace(result, trajectory=None), policy.calls,
            (tuple(world.ca.position), tuple(world.ea.position)))


@settings(SETTINGS, max_examples=25)
@given(tables=st.lists(obstacle_tables(), min_size=1, max_size=4),
       layout=st.sampled_from(sorted(SENSOR_LAYOUTS)),
       task=st.sampled_from(["static", "flee", "random"]),
       seed=st.integers(0, 10_000), stick=st.sampled_from([0.0, 0.9]),
       run_speed=st.sampled_from([2.0, 3.0, 4.5]))
def test_segments_play_the_oracles_trial_over_random_layouts(
        tables: list[dict[str, Any]], layout: str, task: str, seed: int, stick: float,
        run_speed: float) -> None:
    params = layout_world(tables, sensor_layout=layout, e_ca0=400.0, run_speed=run_speed,
                          start_distance=30.0)
    starts = trial_starts(params, seed, 1)
    reference = oracle_trial(params, task, seed, starts, stick)
    assert kernel_trial(params, task, seed, starts, stick, check=False) == reference
    assert kernel_trial(params, task, seed, starts, stick, check=True) == reference


def test_rooms_segments_play_the_oracles_trial_and_skip_steps() -> None:
    params = WorldParams(obstacles=ROOMS, starts="random", start_distance=100.0)
    for seed in range(4):
        starts = trial_starts(params, seed, 1)
        for task in ("static", "flee", "random"):
            reference = oracle_trial(params, task, seed, starts, 0.9)
            assert kernel_trial(params, task, seed, starts, 0.9, check=True) == reference
            assert kernel_trial(params, task, seed, starts, 0.9, check=False) == reference


# ---- containment ------------------------------------------------------------------------------


def _depth(obstacle: Obstacle, x: float, y: float, radius: float) -> float:
    """How far a body at (x, y) overlaps the obstacle (<= 0: not at all)."""
    distance = nearest_point(obstacle.vertices, x, y)[0]
    return radius + (distance if _inside(obstacle, x, y) else -distance)


@settings(SETTINGS, max_examples=25)
@given(tables=st.lists(obstacle_tables(), min_size=1, max_size=4),
       task=st.sampled_from(["static", "flee", "random"]), seed=st.integers(0, 10_000),
       run_speed=st.sampled_from([2.0, 4.9]))
def test_no_body_overlaps_an_obstacle_deeper_than_a_step(
        tables: list[dict[str, Any]], task: str, seed: int, run_speed: float) -> None:
    params = layout_world(tables, e_ca0=300.0, run_speed=run_speed, random_speed="ca")
    result = run_trial(params, RandomPolicy(random.Random(seed)),
                       make_escape_strategy(task, params), random.Random(seed), record=True,
                       starts=trial_starts(params, seed, 1))
    path = result.trajectory
    assert path is not None
    step = max(params.walk_speed, params.run_speed) * (1 + 1e-9)
    for xs, ys in ((path.ca_x, path.ca_y), (path.ea_x, path.ea_y)):
        for x, y in zip(xs, ys, strict=True):
            assert params.radius - step <= x <= params.arena_size - params.radius + step
            assert params.radius - step <= y <= params.arena_size - params.radius + step
            for obstacle in params.obstacles:
                assert _depth(obstacle, x, y, params.radius) <= step, (x, y, obstacle)


def test_an_obstacle_touch_is_a_wall_touch_and_costs_e_wall() -> None:
    """Walking east into a block: one wall touch, then E_walk + E_- a step in contact."""
    block = [{"kind": "polygon", "points": [[200, 200], [220, 200], [220, 300], [200, 300]]}]
    params = WorldParams(obstacles=block, ca_start=(180.0, 250.0), e_ca0=40.0)
    east = 3  # walk_E

    class East:
        def select(self, inputs: tuple[int, ...]) -> int:
            return east

        def reward(self, events: Any) -> None:
            pass

    result = run_trial(params, East(), make_escape_strategy("static", params),
                       random.Random(0), record=True)
    path = result.trajectory
    assert path is not None
    assert result.wall_touches == 1 and max(path.ca_x) < 200.0
    touched = path.wall_touches.index(1) + 1  # the step the contact began
    assert path.energy[touched - 1] - path.energy[touched] == 1.0 + params.e_wall
    names = [ObstacleSensor(params).layout.state_names[i]
             for i in inputs_of(path.ca_inputs[-1])]
    assert names == ["wall_near_E"]
