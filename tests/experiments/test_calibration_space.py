"""Every point of the calibration plan's space files (docs/calibration/space-*.toml) is a valid
world: the readings' names and values are the ones sim accepts, and the EA starts out of the
CA's sight."""

from __future__ import annotations

import itertools
import math
import tomllib
from pathlib import Path

import pytest

from sim import WorldParams

SPACES = sorted((Path(__file__).resolve().parents[2] / "docs" / "calibration").glob("space-*.toml"))


@pytest.mark.parametrize("path", SPACES, ids=[p.stem for p in SPACES])
def test_every_point_of_the_space_is_a_valid_world(path: Path) -> None:
    space = tomllib.loads(path.read_text())
    dims = {key: table["choices"] for key, table in space.get("sim", {}).items()}
    assert dims, path.name
    for values in itertools.product(*dims.values()):
        params = WorldParams(**dict(zip(dims, values, strict=True)))
        assert math.dist(params.ca_start, params.ea_start) > params.vr


def test_the_spaces_name_the_readings() -> None:
    keys = {key for path in SPACES for key in tomllib.loads(path.read_text()).get("sim", {})}
    assert {"sensor_layout", "ea_start", "flee_mode", "flee_speed", "random_redraw"} <= keys


#: Round 3's space files (docs/calibration-plan-3.md).
SPACES3 = sorted((Path(__file__).resolve().parents[2] / "docs" / "calibration")
                 .glob("space3-*.toml"))


def _points(path: Path) -> list[dict[str, object]]:
    dims = {key: table["choices"] for key, table in tomllib.loads(path.read_text())["sim"].items()}
    return [dict(zip(dims, values, strict=True)) for values in itertools.product(*dims.values())]


@pytest.mark.parametrize("path", SPACES3, ids=[p.stem for p in SPACES3])
def test_every_point_of_round_3_is_a_valid_world(path: Path) -> None:
    for point in _points(path):
        params = WorldParams(**point)  # type: ignore[arg-type]
        assert math.dist(params.ca_start, params.ea_start) > params.vr
    assert tomllib.loads(path.read_text())["objective"] == {
        "w_s": 1.0, "w_a": 1.0, "w_t": 0.25, "w_b": 0.0}  # round 2's weights


def test_round_3_screens_at_most_150_points_of_its_plan() -> None:
    counts = {p.stem: len(_points(p)) for p in SPACES3}
    assert sum(counts.values()) == 144 <= 150
    # every reading of the shared keys is screened in every task, once per EA variant
    shared = ("sensor_layout", "run_speed", "detect_trigger", "wall_touch_trigger")
    for task in ("a", "b", "c"):
        readings = {tuple(pt[k] for k in shared) for p in SPACES3
                    if p.stem.startswith(f"space3-{task}-") for pt in _points(p)}
        assert len(readings) == 24, task
