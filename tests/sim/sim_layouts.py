"""A sensor layout for the segment tests besides the registered ones (``split``, ``walls8``,
``other_split_walls8``): 4 sectors x 3 rings, walls by 3 bands, so the planner is tested on
declarations unlike any registered layout's (fewer sectors, more rings)."""

from __future__ import annotations

from typing import Any

from sim import WorldParams
from sim.sensing import SENSOR_LAYOUTS, SensorLayout

NAMES = (*(f"input_{i}" for i in range(24)), "nothing")


def quad_rings(params: WorldParams) -> SensorLayout:
    """The other agent by 4 sectors x 3 rings; each wall by 3 bands (3 radii, near, Vr)."""
    near, vr = params.near, params.vr
    ts = tuple(sorted({min(3 * params.radius, near), near, vr}))

    def wall_inputs(bands: tuple[int, int, int, int]) -> int:
        mask = 0
        for wall, band in enumerate(bands):
            if band < len(ts):
                mask |= 1 << (12 + 3 * wall + min(band, 2))
        return mask

    return SensorLayout(
        name="quad-rings",
        state_names=NAMES,
        wall_distances=ts,
        other_distances=tuple(sorted({near / 2, near, vr})),
        sectors=4,
        wall_inputs=wall_inputs,
        other_inputs=lambda ring, sector: 1 << (3 * sector + min(ring, 2)),
        nothing=24,
    )


#: Test-only layouts, passed to the trial loop directly (``sim.trial.prepare``).
EXTRA = {"quad-rings": quad_rings}
#: Every layout the tests run: the registered ones and the test-only ones.
ALL = {**SENSOR_LAYOUTS, **EXTRA}


def split_params(**changes: Any) -> WorldParams:
    """``WorldParams`` in the ``split`` layout, rounds 1 and 2's default: the tests of its
    inputs and of what depends on them (sectors x near/far) build their worlds with it."""
    return WorldParams(**{"sensor_layout": "split", **changes})
