"""Issue 15's readings of the world (docs/reconstruction.md, "Readings"): the sensor layouts
``walls8`` and ``other_split_walls8`` from hand-placed scenes, against a ray-cast oracle and at
their exact boundaries; the state names of the configured layout; the fleeing EA's ``all17``
and the random EA's ``every_step``, alone and in trials."""

from __future__ import annotations

import math
import random
from collections import Counter

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import chisquare

from sim import (
    DIRECTIONS,
    N_ACTIONS,
    N_STATES,
    SENSOR_LAYOUTS,
    STATE_NAMES,
    STAY,
    Event,
    Sensor,
    WorldParams,
    inputs_of,
    layout_of,
    run_trial,
    state_names,
)
from sim.actions import Gait, action_gait, move_action
from sim.escape import Flee, RandomMoves, all17_weights
from sim.sensing import SQRT_HALF, ray_thresholds

P = WorldParams(sensor_layout="split")  # arena 500, Vr 140, near 70; round 1 and 2's layout
S = SQRT_HALF
FAR = (250.0, 250.0)  # the other agent here is out of sight from the scenes' corners
#: The layouts with the 8 move directions as sectors (other16's tests: test_sim_fidelity3.py).
EIGHT = [name for name in SENSOR_LAYOUTS if name != "other16"]

# ---- the registry and the names ----


def test_the_registered_layouts_are_the_plans() -> None:
    assert list(SENSOR_LAYOUTS) == ["split", "walls8", "other_split_walls8", "other16"]
    for name in SENSOR_LAYOUTS:
        layout = layout_of(WorldParams(sensor_layout=name))
        assert layout.name == name
        assert len(layout.state_names) == len(set(layout.state_names)) == N_STATES
        assert layout.state_names[layout.nothing] == "nothing" and layout.nothing == 24
        assert layout.sectors == (16 if name == "other16" else 8) and layout.reach == P.vr


def test_state_names_come_from_the_configured_layout() -> None:
    assert state_names(P) == STATE_NAMES  # split: round 1's names, unchanged
    d = DIRECTIONS
    assert state_names(WorldParams(sensor_layout="walls8")) == (
        *(f"other_{x}" for x in d), *(f"wall_near_{x}" for x in d),
        *(f"wall_far_{x}" for x in d), "nothing")
    assert state_names(WorldParams(sensor_layout="other_split_walls8")) == (
        *(f"other_near_{x}" for x in d), *(f"other_far_{x}" for x in d),
        *(f"wall_{x}" for x in d), "nothing")
    # The sensor of a world reads its configured layout.
    assert Sensor(WorldParams(sensor_layout="walls8")).layout.name == "walls8"


def names(params: WorldParams, mask: int) -> set[str]:
    return {state_names(params)[i] for i in inputs_of(mask)}


def ca_sees(params: WorldParams, x: float, y: float, other: tuple[float, float] = FAR) -> set[str]:
    return names(params, Sensor(params).sense(x, y, *other)[0])


# ---- walls8 and other_split_walls8 by hand ----

W8 = WorldParams(sensor_layout="walls8")
OS = WorldParams(sensor_layout="other_split_walls8")


def test_declared_wall_distances() -> None:
    assert layout_of(W8).wall_distances == (70 * S, 70.0, 140 * S, 140.0)
    assert layout_of(W8).other_distances == (140.0,)
    assert layout_of(OS).wall_distances == (140 * S, 140.0)
    assert layout_of(OS).other_distances == (70.0, 140.0)
    # near_fraction 1: near = Vr, one distance per ray once
    assert layout_of(WorldParams(sensor_layout="walls8", near_fraction=1.0)).wall_distances == (
        140 * S, 140.0)


def test_walls8_scenes() -> None:
    # 50 from the E wall: E near; the NE and SE rays meet it after 70.7 (far); N, S: 250.
    assert ca_sees(W8, 450.0, 250.0, (250.0, 250.0)) == {
        "wall_near_E", "wall_far_NE", "wall_far_SE"}
    # In the SW corner, 30 from two walls: S, W, and the three rays towards them, all near.
    assert ca_sees(W8, 30.0, 30.0) == {
        "wall_near_S", "wall_near_W", "wall_near_SW", "wall_near_SE", "wall_near_NW"}
    # 100 from the N wall: N far; NE and NW meet it after 141.4, beyond Vr.
    assert ca_sees(W8, 250.0, 400.0, (250.0, 100.0)) == {"wall_far_N"}
    assert ca_sees(W8, 250.0, 250.0, (400.0, 400.0)) == {"nothing"}


def test_other_split_walls8_scenes() -> None:
    assert ca_sees(OS, 450.0, 250.0, (250.0, 250.0)) == {"wall_E", "wall_NE", "wall_SE"}
    assert ca_sees(OS, 250.0, 400.0, (250.0, 100.0)) == {"wall_N"}
    assert ca_sees(OS, 250.0, 401.5, (250.0, 100.0)) == {"wall_N", "wall_NE", "wall_NW"}
    assert ca_sees(OS, 30.0, 30.0) == {"wall_S", "wall_W", "wall_SW", "wall_SE", "wall_NW"}


@pytest.mark.parametrize("sector", range(8))
@pytest.mark.parametrize("distance", [50.0, 70.0, 100.0, 140.0])
def test_the_other_agent_by_sector(sector: int, distance: float) -> None:
    bearing = math.radians(45 * sector)
    ex, ey = 250 + distance * math.sin(bearing), 250 + distance * math.cos(bearing)
    d, back = DIRECTIONS[sector], DIRECTIONS[(sector + 4) % 8]
    for params in (W8, OS):
        ca, ea, visible = Sensor(params).sense(250.0, 250.0, ex, ey)
        assert visible and names(params, ca) <= {f"other_{d}", f"other_near_{d}",
                                                  f"other_far_{d}"}  # the CA is far from walls
        ea_other = {n for n in names(params, ea) if n.startswith("other_")}  # it may see one
        if params is W8:  # no near/far
            assert (names(params, ca), ea_other) == ({f"other_{d}"}, {f"other_{back}"})
        else:
            band = "near" if distance <= 70.0 else "far"
            assert names(params, ca) == {f"other_{band}_{d}"}
            assert ea_other == {f"other_{band}_{back}"}


@pytest.mark.parametrize("distance", [70.0, 140.0])
def test_exact_boundaries_are_within(distance: float) -> None:
    # A diagonal's threshold is the declared float distance * sqrt(1/2), from the W wall
    # line (x itself, no rounding); a cardinal's is the distance itself.
    t = distance * S
    level = "near" if distance == 70.0 else "far"
    at = ca_sees(W8, t, 250.0)
    assert {f"wall_{level}_SW", f"wall_{level}_NW"} <= at
    beyond = ca_sees(W8, math.nextafter(t, math.inf), 250.0)
    assert not {f"wall_{level}_SW", f"wall_{level}_NW"} & beyond
    assert f"wall_{level}_W" in ca_sees(W8, distance, 250.0)
    assert f"wall_{level}_W" not in ca_sees(W8, math.nextafter(distance, math.inf), 250.0)


def test_every_input_is_reachable() -> None:
    for name in SENSOR_LAYOUTS:
        params = WorldParams(sensor_layout=name)
        sensor, seen = Sensor(params), set()
        grid = [5.0 + 7.3 * i for i in range(68)]
        for x in grid:
            for y in grid:
                seen.update(inputs_of(sensor.sense(x, y, 495.0, 495.0)[0]))
        for sector in range(16):
            for distance in (30.0, 100.0):
                b = math.radians(22.5 * sector)
                seen.update(inputs_of(sensor.sense(250, 250, 250 + distance * math.sin(b),
                                                   250 + distance * math.cos(b))[0]))
        assert seen == set(range(N_STATES)), name


def ray_oracle(x: float, y: float, arena: float, near: float, vr: float) -> list[int]:
    """Per direction, 0 (a wall within near), 1 (within Vr) or 2 (none): the distance along
    the ray to the first wall line it meets, cast directly."""
    levels = []
    for d in range(8):
        ux, uy = math.sin(math.radians(45 * d)), math.cos(math.radians(45 * d))
        hits = []
        if ux > 1e-12:
            hits.append((arena - x) / ux)
        if ux < -1e-12:
            hits.append(x / -ux)
        if uy > 1e-12:
            hits.append((arena - y) / uy)
        if uy < -1e-12:
            hits.append(y / -uy)
        t = min(hits)
        levels.append(0 if t <= near else 1 if t <= vr else 2)
    return levels


@settings(max_examples=400, deadline=None)
@given(x=st.floats(5.0, 495.0), y=st.floats(5.0, 495.0),
       vr=st.sampled_from([140.0, 60.0, 250.0]), near_fraction=st.sampled_from([0.5, 0.8, 1.0]))
def test_wall_rays_match_a_ray_cast(x: float, y: float, vr: float, near_fraction: float) -> None:
    w8 = WorldParams(sensor_layout="walls8", vr=vr, near_fraction=near_fraction)
    os_ = WorldParams(sensor_layout="other_split_walls8", vr=vr, near_fraction=near_fraction)
    near = w8.near
    # Off the boundaries only: there the oracle's sqrt(2) * g and the declared g <= t * sqrt(1/2)
    # may round apart (the declared form is the definition).
    ts = ray_thresholds((near, vr))
    gaps = (x, y, 500 - x, 500 - y)
    if any(abs(g - t) < 1e-9 for g in gaps for t in ts):
        return
    levels = ray_oracle(x, y, 500.0, near, vr)
    far = (x + 250.0) % 490 + 5, (y + 250.0) % 490 + 5
    if math.dist((x, y), far) <= vr:
        far = (5.0 if x > 250 else 495.0, 5.0 if y > 250 else 495.0)
        if math.dist((x, y), far) <= vr:
            return
    w8_mask = Sensor(w8).sense(x, y, *far)[0]
    os_mask = Sensor(os_).sense(x, y, *far)[0]
    for d in range(8):
        assert bool(w8_mask >> (8 + d) & 1) == (levels[d] == 0), d
        assert bool(w8_mask >> (16 + d) & 1) == (levels[d] == 1), d
        assert bool(os_mask >> (16 + d) & 1) == (levels[d] <= 1), d
    assert (w8_mask == 1 << 24) == all(v == 2 for v in levels)


# ---- the fleeing EA: all17, and fleeing by the configured layout ----


def test_all17_weights() -> None:
    for away in range(8):
        w = all17_weights(away)
        assert len(w) == N_ACTIONS and w[STAY] == 1.0
        assert math.isclose(sum(w), 17.0)
        assert w[move_action(Gait.WALK, away)] == w[move_action(Gait.RUN, away)] == 2.0
        assert w[move_action(Gait.WALK, away + 4)] == w[move_action(Gait.RUN, away + 4)] == 0.0
        assert w[move_action(Gait.WALK, away + 2)] == 1.0  # at right angles: 1 + cos 90° = 1


@pytest.mark.parametrize("layout", EIGHT)
@pytest.mark.parametrize("sector", [0, 3, 6])
def test_all17_picks_by_its_weights(layout: str, sector: int) -> None:
    params = WorldParams(sensor_layout=layout, flee_mode="all17")
    seen = layout_of(params).state_names.index(
        f"other_{DIRECTIONS[sector]}" if layout == "walls8" else f"other_far_{DIRECTIONS[sector]}")
    flee, rng, n = Flee(params), random.Random(4), 17000
    counts = Counter(flee.select((seen,), rng) for _ in range(n))
    w = all17_weights((sector + 4) % 8)
    assert {a for a in range(N_ACTIONS) if w[a] > 0} == set(counts)  # never towards the CA
    observed = [counts[a] for a in range(N_ACTIONS) if w[a] > 0]
    expected = [w[a] / 17 * n for a in range(N_ACTIONS) if w[a] > 0]
    assert chisquare(observed, expected, ddof=0).pvalue > 1e-3
    # and not uniform over the 17 (p ~ 0 at this n)
    assert chisquare([counts[a] for a in range(N_ACTIONS)]).pvalue < 1e-6


def test_flee_reads_the_ca_through_the_configured_layout() -> None:
    rng = random.Random(0)
    for layout in EIGHT:
        params = WorldParams(sensor_layout=layout, flee_weights=(1.0, 0.0, 0.0))
        names_ = layout_of(params).state_names
        flee = Flee(params)
        for i, name in enumerate(names_):
            action = flee.select((i,), rng)
            if name.startswith("other_"):  # the CA to the <d>: walk straight away
                d = DIRECTIONS.index(name.rsplit("_", 1)[1])
                assert action == move_action(Gait.WALK, d + 4), name
            else:  # walls, nothing: stay
                assert action == STAY, name


def test_all17_velocities_walk_and_run() -> None:
    flee = Flee(WorldParams(flee_mode="all17", flee_speed=0.25))
    table = flee.velocity_table
    assert table[STAY] == (0.0, 0.0)
    assert table[move_action(Gait.WALK, 2)] == (0.25, 0.25 * math.cos(math.radians(90)))
    assert table[move_action(Gait.RUN, 2)] == (0.5, 0.5 * math.cos(math.radians(90)))
    # away3 walks only, so its run entries are never used; they are the walk speed
    assert Flee(WorldParams()).velocity_table[move_action(Gait.RUN, 0)] == (0.0, 0.25)


class Still:
    def select(self, inputs: tuple[int, ...]) -> int:
        return STAY

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


def test_all17_in_a_trial_flees_at_walk_and_run_speeds() -> None:
    params = WorldParams(ca_start=(150.0, 250.0), ea_start=(250.0, 250.0), e_ca0=400.0,
                         flee_mode="all17", flee_speed=0.5, hold_limit=3)
    result = run_trial(params, Still(), Flee(params), random.Random(2), record=True)
    traj = result.trajectory
    assert traj is not None
    gaits = Counter(action_gait(a) for a in traj.ea_action)
    assert gaits[Gait.WALK] and gaits[Gait.RUN] and gaits[Gait.STAY]
    steps = {round(math.dist((traj.ea_x[t], traj.ea_y[t]), (traj.ea_x[t + 1], traj.ea_y[t + 1])),
                   9) for t in range(result.steps)}
    assert steps <= {0.0, 0.5, 1.0}


# ---- the random EA: every_step ----


class CountingRandom(RandomMoves):
    def __init__(self, params: WorldParams) -> None:
        super().__init__(params)
        self.calls = 0

    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        self.calls += 1
        return super().select(inputs, rng)


@pytest.mark.parametrize("segments", [True, False])
def test_every_step_draws_at_every_step(segments: bool) -> None:
    params = WorldParams(e_ca0=500.0, random_redraw="every_step")
    ea = CountingRandom(params)
    assert ea.selects_every_step
    result = run_trial(params, Still(), ea, random.Random(3), segments=segments)
    assert result.steps == 500 and ea.calls == 500
    # on_change: only when its inputs change or every hold_limit (20) steps
    on_change = CountingRandom(WorldParams(e_ca0=500.0))
    assert not on_change.selects_every_step
    run_trial(on_change.params, Still(), on_change, random.Random(3), segments=segments)
    assert 25 <= on_change.calls < 100


def test_every_step_draws_uniformly_and_moves() -> None:
    params = WorldParams(e_ca0=1700.0, random_redraw="every_step", hold_limit=0)
    result = run_trial(params, Still(), RandomMoves(params), random.Random(8), record=True)
    traj = result.trajectory
    assert traj is not None and result.steps == 1700
    counts = Counter(traj.ea_action)
    assert chisquare([counts[a] for a in range(N_ACTIONS)]).pvalue > 1e-3
