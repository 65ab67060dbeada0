"""The 25 inputs of docs/design.md §2 from hand-placed scenes: every other-agent state (8 sectors x
near/far), every wall state, ``nothing``; distances exactly at Vr and at near (<= counts as
within) and just beyond; sector boundaries on, and either side of, the 22.5° lines."""

from __future__ import annotations

import math

import pytest
from sim_layouts import split_params

from sim import DIRECTIONS, N_STATES, NOTHING, STATE_NAMES, Sensor, inputs_of
from sim.sensing import WALLS, other_state, sector_of, wall_state

P = split_params()  # arena 500, Vr 140, near 70
SENSOR = Sensor(P)
C = 250.0  # the centre: 250 from every wall, so no wall is within Vr
TINY = 1e-9


def names(mask: int) -> list[str]:
    return [STATE_NAMES[i] for i in inputs_of(mask)]


def sense(cx: float, cy: float, ex: float, ey: float) -> tuple[list[str], list[str], bool]:
    ca, ea, visible = SENSOR.sense(cx, cy, ex, ey)
    return names(ca), names(ea), visible


def test_state_names_are_the_25_inputs_in_index_order() -> None:
    assert N_STATES == len(STATE_NAMES) == 25
    assert len(set(STATE_NAMES)) == 25
    assert STATE_NAMES[NOTHING] == "nothing"
    for s in range(8):
        assert STATE_NAMES[other_state(s, True)] == f"other_near_{DIRECTIONS[s]}"
        assert STATE_NAMES[other_state(s, False)] == f"other_far_{DIRECTIONS[s]}"
    for w in range(4):
        assert STATE_NAMES[wall_state(w, True)] == f"wall_near_{WALLS[w]}"
        assert STATE_NAMES[wall_state(w, False)] == f"wall_far_{WALLS[w]}"


def test_inputs_of_lists_every_set_bit_sorted() -> None:
    assert inputs_of(0) == ()
    assert inputs_of((1 << N_STATES) - 1) == tuple(range(N_STATES))
    assert inputs_of((1 << 24) | (1 << 0) | (1 << 13)) == (0, 13, 24)


# ---- the other agent: 8 sectors x near / far, seen from the middle of the arena ----


@pytest.mark.parametrize("sector", range(8))
@pytest.mark.parametrize(("distance", "band"), [(50.0, "near"), (100.0, "far")])
def test_other_agent_in_each_sector_near_and_far(sector: int, distance: float, band: str) -> None:
    bearing = math.radians(45 * sector)  # the sector's centre line (clockwise from north)
    ex = C + distance * math.sin(bearing)
    ey = C + distance * math.cos(bearing)
    ca, ea, visible = sense(C, C, ex, ey)
    assert visible
    assert ca == [f"other_{band}_{DIRECTIONS[sector]}"]
    # The EA sees the CA in the opposite sector, same band; it is >= 150 from every wall.
    assert ea == [f"other_{band}_{DIRECTIONS[(sector + 4) % 8]}"]


def test_every_other_agent_state_is_reachable() -> None:
    seen: set[int] = set()
    for sector in range(8):
        for distance in (30.0, 139.0):
            b = math.radians(45 * sector)
            ca, ea, _ = SENSOR.sense(C, C, C + distance * math.sin(b), C + distance * math.cos(b))
            seen.update(inputs_of(ca & 0xFFFF))  # the other-agent bits only
            seen.update(inputs_of(ea & 0xFFFF))
    assert seen == set(range(16))


@pytest.mark.parametrize(
    ("dx", "dy", "expected"),
    [
        (140.0, 0.0, "other_far_E"),  # exactly Vr (d^2 == Vr^2 exactly): within
        (140.0 + 1e-9, 0.0, None),  # just beyond Vr
        (0.0, -140.0, "other_far_S"),
        (-84.0, 112.0, "other_far_NW"),  # 3-4-5 triangle: exactly 140, bearing -36.87°
        (70.0, 0.0, "other_near_E"),  # exactly near = Vr/2: near
        (70.0 + 1e-9, 0.0, "other_far_E"),  # just beyond near
        (42.0, -56.0, "other_near_SE"),  # exactly 70 on a slant, bearing 143.13°
        (42.0, -56.0 - 1e-9, "other_far_SE"),
        (0.0, 139.999999, "other_far_N"),
    ],
)
def test_other_agent_distance_boundaries(dx: float, dy: float, expected: str | None) -> None:
    ca, ea, visible = sense(C, C, C + dx, C + dy)
    assert visible is (expected is not None)
    assert ca == ([expected] if expected else ["nothing"])
    if expected is None:
        assert ea == (["wall_far_E"] if dx > 0 else ["nothing"])  # the EA at x = 390


def test_other_agent_out_of_range_sees_nothing_both_ways() -> None:
    ca, ea, visible = sense(C, C, 450.0, 450.0)
    assert not visible
    assert ca == ["nothing"]
    assert ea == ["wall_near_N", "wall_near_E"]  # the EA is 50 from the N and E walls


# ---- sector boundaries ----

BOUNDARIES = [(k, 22.5 + 45 * k) for k in range(8)]  # boundary between sector k and k + 1


def _at_bearing(deg: float, distance: float = 100.0) -> tuple[float, float]:
    b = math.radians(deg if deg <= 180 else deg - 360)  # atan2's range (-180°, 180°]
    return distance * math.sin(b), distance * math.cos(b)


@pytest.mark.parametrize(("k", "deg"), BOUNDARIES)
def test_bearing_exactly_on_a_boundary_belongs_to_the_clockwise_sector(k: int, deg: float) -> None:
    dx, dy = _at_bearing(deg)
    # The point's float bearing is the float nearest the boundary, so this is as "exactly on
    # the boundary" as floats allow (checked, not assumed).
    assert math.atan2(dx, dy) == math.radians(deg if deg <= 180 else deg - 360)
    clockwise = (k + 1) % 8
    assert sector_of(dx, dy) == clockwise
    ca, ea, _ = sense(C, C, C + dx, C + dy)
    assert ca == [f"other_far_{DIRECTIONS[clockwise]}"]
    # Opposite sector for the EA; also the clockwise one of the opposite boundary.
    assert ea == [f"other_far_{DIRECTIONS[(clockwise + 4) % 8]}"]


@pytest.mark.parametrize(("k", "deg"), BOUNDARIES)
@pytest.mark.parametrize(("side", "offset"), [("before", -1e-6), ("after", 1e-6)])
def test_bearings_just_either_side_of_a_boundary(
    k: int, deg: float, side: str, offset: float
) -> None:
    dx, dy = _at_bearing(deg + offset)
    expected = k if side == "before" else (k + 1) % 8
    assert sector_of(dx, dy) == expected
    ca, ea, _ = sense(C, C, C + dx, C + dy)
    assert ca == [f"other_far_{DIRECTIONS[expected]}"]
    assert ea == [f"other_far_{DIRECTIONS[(expected + 4) % 8]}"]
    assert sector_of(-dx, -dy) == (expected + 4) % 8  # the EA's own bearing agrees


@pytest.mark.parametrize(
    ("dx", "dy", "sector"),
    [
        (0.0, 1.0, 0),
        (1.0, 1.0, 1),
        (1.0, 0.0, 2),
        (1.0, -1.0, 3),
        (0.0, -1.0, 4),
        (-0.0, -1.0, 4),  # atan2(-0.0, -1) = -pi: still south
        (-1.0, -1.0, 5),
        (-1.0, 0.0, 6),
        (-1.0, 1.0, 7),
        (-0.0, 1.0, 0),
    ],
)
def test_exact_axes_and_diagonals(dx: float, dy: float, sector: int) -> None:
    assert sector_of(dx, dy) == sector
    ca, ea, _ = sense(C, C, C + 40 * dx, C + 40 * dy)  # 40 or 56.6 away
    assert ca == [f"other_near_{DIRECTIONS[sector]}"]
    assert ea == [f"other_near_{DIRECTIONS[(sector + 4) % 8]}"]


# ---- walls ----

# CA position at distance d from each wall, and an EA on the far side (> 200 from the CA).
_WALL_AT = {
    "N": lambda d: (C, 500.0 - d),
    "E": lambda d: (500.0 - d, C),
    "S": lambda d: (C, d),
    "W": lambda d: (d, C),
}
_EA_OPPOSITE = {"N": (C, 20.0), "E": (20.0, C), "S": (C, 480.0), "W": (480.0, C)}


@pytest.mark.parametrize("wall", WALLS)
@pytest.mark.parametrize(
    ("distance", "expected"),
    [
        (6.0, "near"),
        (70.0, "near"),  # exactly near: near
        (70.0 + 1e-9, "far"),
        (100.0, "far"),
        (140.0, "far"),  # exactly Vr: within
        (140.0 + 1e-9, None),
    ],
)
def test_each_wall_near_far_and_out_of_range(
    wall: str, distance: float, expected: str | None
) -> None:
    cx, cy = _WALL_AT[wall](distance)
    ca, _, visible = sense(cx, cy, *_EA_OPPOSITE[wall])
    assert not visible
    assert ca == ([f"wall_{expected}_{wall}"] if expected else ["nothing"])


def test_corner_sees_two_walls_and_the_other_agent() -> None:
    # CA near the south-west corner, EA far to its north-east: all three inputs at once.
    ca, ea, visible = sense(30.0, 100.0, 30.0 + 60.0, 100.0 + 80.0)  # EA 100 away
    assert visible
    assert ca == ["other_far_NE", "wall_near_W", "wall_far_S"]
    assert ea == ["other_far_SW", "wall_far_W"]  # EA at x = 90 (far W), y = 180 (> Vr from S)


def test_every_wall_state_and_nothing_is_reachable() -> None:
    seen: set[int] = set()
    for wall in WALLS:
        for d in (10.0, 120.0, 200.0):
            cx, cy = _WALL_AT[wall](d)
            seen.update(inputs_of(SENSOR.walls(cx, cy) or 1 << NOTHING))
    assert seen == set(range(16, 25))


def test_walls_use_distance_to_the_wall_line_not_the_corner() -> None:
    # 140 from both the S and W lines (the corner itself is 198 away): both walls far.
    assert names(SENSOR.walls(140.0, 140.0)) == ["wall_far_S", "wall_far_W"]
    assert names(SENSOR.walls(70.0, 360.0)) == ["wall_near_W", "wall_far_N"]  # in index order


def test_custom_vr_and_near_fraction() -> None:
    sensor = Sensor(split_params(vr=60.0, near_fraction=0.25))  # near = 15
    ca, _, visible = sensor.sense(C, C, C - 15.0, C)
    assert visible and names(ca) == ["other_near_W"]
    ca, _, _ = sensor.sense(C, C, C - 15.5, C)
    assert names(ca) == ["other_far_W"]
    ca, _, visible = sensor.sense(C, C, C - 60.5, C)
    assert not visible and names(ca) == ["nothing"]
    assert names(sensor.walls(60.0, 15.0)) == ["wall_near_S", "wall_far_W"]
