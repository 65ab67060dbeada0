"""Sensor layouts for the segment tests besides the registered ones: shaped like issue 15's
candidates (direction only with walls in 8 directions; 4 sectors x 3 rings), so the planner is
tested on declarations other than round 1's."""

from __future__ import annotations

import math

from sim import WorldParams
from sim.sensing import SENSOR_LAYOUTS, SensorLayout

NAMES = (*(f"input_{i}" for i in range(24)), "nothing")


def direction_walls8(params: WorldParams) -> SensorLayout:
    """The other agent by 8 directions only (within Vr); walls in 8 directions x near/far,
    a diagonal's distance being the nearer wall's times sqrt(2) (a ray cast)."""
    near, vr, s = params.near, params.vr, math.sqrt(0.5)
    ts = tuple(sorted({near * s, near, vr * s, vr}))

    def within(band: int, t: float) -> bool:  # distance <= t, for a threshold of ts
        return band <= ts.index(t)

    def wall_inputs(bands: tuple[int, int, int, int]) -> int:
        mask = 0
        for d in range(8):
            if d % 2 == 0:  # N, E, S, W: that wall
                b, lim_near, lim_far = bands[d // 2], near, vr
            else:  # NE, SE, SW, NW: the nearer of the two walls, along the diagonal
                b, lim_near, lim_far = min(bands[d // 2], bands[(d // 2 + 1) % 4]), near * s, vr * s
            if within(b, lim_near):
                mask |= 1 << (8 + d)
            elif within(b, lim_far):
                mask |= 1 << (16 + d)
        return mask

    return SensorLayout(
        name="direction-walls8",
        state_names=NAMES,
        wall_distances=ts,
        other_distances=(vr,),
        sectors=8,
        wall_inputs=wall_inputs,
        other_inputs=lambda ring, sector: 1 << sector,
        nothing=24,
    )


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


#: Every layout the tests run: the registered ones and these.
ALL = {**SENSOR_LAYOUTS, "direction-walls8": direction_walls8, "quad-rings": quad_rings}
