"""WorldParams validation: every bad value raises a ValueError that names the field (as the
config key, e.g. ``sim.vr``), the value and what is allowed."""

from __future__ import annotations

import dataclasses
import math
import re

import pytest

from sim import WorldParams

BAD = [
    # field, value, message (a regex, matched from the start of the message)
    ("vr", -1.0, r"sim\.vr = -1: must be > 0"),
    ("vr", 0.0, r"sim\.vr = 0: must be > 0"),
    ("vr", math.nan, r"sim\.vr = nan: must be a finite number"),
    ("vr", math.inf, r"sim\.vr = inf: must be a finite number"),
    ("vr", True, r"sim\.vr = True: must be a number"),
    ("vr", "140", r"sim\.vr = '140': must be a number"),
    ("arena_size", -500.0, r"sim\.arena_size = -500: must be > 0"),
    ("radius", 0.0, r"sim\.radius = 0: must be > 0$"),
    ("radius", 250.0, r"sim\.radius = 250: must be < arena_size / 2 = 250$"),  # = arena / 2
    ("radius", 300.0, r"sim\.radius = 300"),
    ("walk_speed", 5.0, r"sim\.walk_speed = 5: must be < radius = 5$"),  # = radius
    ("walk_speed", 0.0, r"sim\.walk_speed = 0: must be > 0$"),
    ("run_speed", 7.5, r"sim\.run_speed = 7.5: must be < radius = 5$"),
    ("flee_speed", 5.0, r"sim\.flee_speed = 5: must be < radius = 5$"),
    ("flee_speed", -1.0, r"sim\.flee_speed = -1"),
    ("near_fraction", 0.0, r"sim\.near_fraction = 0: must be > 0 and <= 1"),
    ("near_fraction", 1.5, r"sim\.near_fraction = 1.5: must be > 0 and <= 1"),
    ("ca_start", (600.0, 250.0), r"sim\.ca_start\[0\] = 600: must be >= 5 and <= 495"),
    ("ca_start", (250.0, 4.0), r"sim\.ca_start\[1\] = 4: must be >= 5"),  # overlaps the wall
    ("ea_start", (-1.0, 250.0), r"sim\.ea_start\[0\] = -1"),
    ("ea_start", (250.0, math.nan), r"sim\.ea_start\[1\] = nan: must be a finite number"),
    ("ea_start", (1.0, 2.0, 3.0), r"sim\.ea_start = \(1\.0, 2\.0, 3\.0\): must be a pair"),
    ("ea_start", "ab", r"sim\.ea_start = 'ab': must be a pair"),
    ("ea_start", 250.0, r"sim\.ea_start = 250\.0: must be a pair"),
    ("e_ca0", 0.0, r"sim\.e_ca0 = 0: must be > 0"),
    ("e_run", 0.0, r"sim\.e_run = 0: must be > 0"),
    ("e_walk", -1.0, r"sim\.e_walk = -1: must be > 0"),
    ("e_tired", 0.0, r"sim\.e_tired = 0: must be > 0"),
    ("e_run", True, r"sim\.e_run = True: must be a number"),
    ("e_wall", -0.5, r"sim\.e_wall = -0.5: must be >= 0"),
    ("e_wall", math.inf, r"sim\.e_wall = inf: must be a finite number"),
    ("hold_limit", 2.5, r"sim\.hold_limit = 2\.5: must be an integer"),
    ("hold_limit", 50.0, r"sim\.hold_limit = 50\.0: must be an integer"),
    ("hold_limit", -1, r"sim\.hold_limit = -1: must be an integer >= 0"),
    ("hold_limit", True, r"sim\.hold_limit = True: must be an integer"),
    ("hold_limit", "50", r"sim\.hold_limit = '50': must be an integer"),
    ("reward_capture", 1, r"sim\.reward_capture = 1: must be true or false"),
    ("reward_detect", "yes", r"sim\.reward_detect = 'yes': must be true or false"),
    ("reward_wall_touch", None, r"sim\.reward_wall_touch = None: must be true or false"),
    ("reward_lose_sight", 0.0, r"sim\.reward_lose_sight = 0\.0: must be true or false"),
    ("flee_weights", (1.0, 1.0), r"sim\.flee_weights = \(1\.0, 1\.0\): must be a list of 3"),
    ("flee_weights", (1.0, 1.0, 1.0, 1.0), r"sim\.flee_weights = .*: must be a list of 3"),
    ("flee_weights", (2.0, -1.0, 1.0), r"sim\.flee_weights\[1\] = -1: must be >= 0"),
    ("flee_weights", (0.0, 0.0, 0.0), r"sim\.flee_weights = \[0\.0, 0\.0, 0\.0\]: .*not all be 0"),
    ("flee_weights", (2.0, math.nan, 1.0), r"sim\.flee_weights\[1\] = nan"),
    ("flee_weights", "211", r"sim\.flee_weights = '211': must be a list of 3"),
    ("sensor_layout", "sector-near-far",
     r"sim\.sensor_layout = 'sector-near-far': must be one of split, walls8, other_split_walls8"),
    ("sensor_layout", 8, r"sim\.sensor_layout = 8: must be one of split"),
    ("flee_mode", "away", r"sim\.flee_mode = 'away': must be one of away3, all17"),
    ("flee_mode", None, r"sim\.flee_mode = None: must be one of away3, all17"),
    ("random_redraw", "always",
     r"sim\.random_redraw = 'always': must be one of on_change, every_step"),
]


@pytest.mark.parametrize(("field", "value", "message"), BAD, ids=[f"{f}={v!r}" for f, v, _ in BAD])
def test_bad_value_names_the_field(field: str, value: object, message: str) -> None:
    with pytest.raises(ValueError, match="^" + message):
        WorldParams(**{field: value})


@pytest.mark.parametrize(
    ("ca", "ea"),
    [
        ((150.0, 250.0), (160.0, 250.0)),  # exactly 2 * radius apart: touching
        ((150.0, 250.0), (159.9, 250.0)),  # overlapping
        ((150.0, 250.0), (156.0, 258.0)),  # 10 apart on a slant
        ((150.0, 250.0), (150.0, 250.0)),  # same place
    ],
)
def test_starts_touching_each_other_are_rejected(
    ca: tuple[float, float], ea: tuple[float, float]
) -> None:
    with pytest.raises(
        ValueError, match=re.escape(f"sim.ca_start = {list(ca)} and sim.ea_start = {list(ea)}")
    ):
        WorldParams(ca_start=ca, ea_start=ea)


def test_limits_follow_the_other_fields() -> None:
    # speed < radius is checked against the radius given, not the default one
    WorldParams(radius=10.0, walk_speed=9.0, run_speed=9.5, flee_speed=9.9)
    with pytest.raises(ValueError, match=r"^sim\.run_speed = 2: must be < radius = 2$"):
        WorldParams(radius=2.0, walk_speed=1.0)
    with pytest.raises(ValueError, match=r"^sim\.radius = 50: must be < arena_size / 2 = 50$"):
        WorldParams(arena_size=100.0, radius=50.0)
    with pytest.raises(ValueError, match=r"^sim\.ca_start\[0\] = 150: must be >= 5 and <= 95"):
        WorldParams(arena_size=100.0)


def test_all17_runs_below_the_radius() -> None:
    # all17 runs at twice the flee speed: that must stay below the radius too.
    WorldParams(flee_mode="all17", flee_speed=2.4)
    WorldParams(flee_mode="away3", flee_speed=4.9)
    with pytest.raises(ValueError, match=r'^sim\.flee_speed = 2\.5: with sim\.flee_mode = "all17" '
                       r"the EA runs at 2 \* flee_speed = 5, which must be < radius = 5"):
        WorldParams(flee_mode="all17", flee_speed=2.5)
    WorldParams(flee_mode="all17", flee_speed=1.0)  # the calibration plan's literal speed


@pytest.mark.parametrize("ea_start", [(350.0, 250.0), (480.0, 250.0), (450.0, 450.0)])
def test_the_calibration_plans_ea_starts_are_valid_and_out_of_sight(
    ea_start: tuple[float, float]
) -> None:
    # docs/calibration-plan.md: the CA at (150, 250) throughout; 200, 330 and 361 apart.
    p = WorldParams(ea_start=ea_start)
    assert p.ca_start == (150.0, 250.0)
    distance = math.dist(p.ca_start, p.ea_start)
    assert distance > p.vr
    assert round(distance) in (200, 330, 361)
    # Clear of every wall (no contact at the start).
    assert min(*ea_start, 500 - ea_start[0], 500 - ea_start[1]) > p.radius


def test_good_values_are_normalised() -> None:
    p = WorldParams(vr=100, ca_start=[10, 20], ea_start=(30, 40), flee_weights=[1, 0, 0])  # type: ignore[arg-type]
    assert p.vr == 100.0 and type(p.vr) is float
    assert p.ca_start == (10.0, 20.0) and type(p.ca_start) is tuple
    assert p.ea_start == (30.0, 40.0)
    assert p.flee_weights == (1.0, 0.0, 0.0)
    assert p.near == 50.0
    # Boundary values that are allowed
    WorldParams(e_wall=0.0, hold_limit=0, near_fraction=1.0, ca_start=(5.0, 495.0))
    WorldParams(ca_start=(150.0, 250.0), ea_start=(160.000001, 250.0))


def test_params_are_frozen_and_defaults_match_the_design() -> None:
    """docs/design.md §2's values, but hold_limit and flee_speed as calibrated
    (docs/reconstruction.md)."""
    p = WorldParams()
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.vr = 1.0  # type: ignore[misc]
    assert (p.arena_size, p.radius, p.walk_speed, p.run_speed, p.vr) == (500, 5, 1, 2, 140)
    assert (p.ca_start, p.ea_start) == ((150, 250), (350, 250))
    assert (p.e_ca0, p.e_run, p.e_walk, p.e_tired, p.e_wall) == (2000, 3, 1, 1, 3)
    assert p.hold_limit == 20 and p.flee_weights == (2, 1, 1) and p.flee_speed == 0.25
    # Issue 15's readings; the layout other16 since Fidelity III (split before it).
    assert (p.sensor_layout, p.flee_mode, p.random_redraw) == ("other16", "away3", "on_change")
    # Every field documents its meaning and allowed range.
    for f in dataclasses.fields(WorldParams):
        assert f.metadata["doc"] and f.metadata["allowed"], f.name
