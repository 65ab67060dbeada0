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
