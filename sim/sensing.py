"""The agents' 25 inputs (DESIGN §2, reconstruction): the other agent within Vr by direction
sector and near/far, each wall within Vr near/far, or nothing. An agent's inputs at a step are
the set of all that apply, kept as a bit mask (bit i = state i) so "unchanged" is one compare."""

from __future__ import annotations

import math

from sim.actions import DIRECTIONS
from sim.params import WorldParams

__all__ = [
    "NOTHING",
    "N_STATES",
    "STATE_NAMES",
    "WALLS",
    "Sensor",
    "inputs_of",
    "other_state",
    "sector_of",
    "wall_state",
]

#: The four walls in the order their states are numbered.
WALLS: tuple[str, ...] = ("N", "E", "S", "W")

N_STATES = 25
#: State 24: neither the other agent nor a wall within Vr.
NOTHING = 24

STATE_NAMES: tuple[str, ...] = (
    *(f"other_near_{d}" for d in DIRECTIONS),
    *(f"other_far_{d}" for d in DIRECTIONS),
    *(f"wall_near_{w}" for w in WALLS),
    *(f"wall_far_{w}" for w in WALLS),
    "nothing",
)

_EIGHTH = math.pi / 8
_QUARTER = math.pi / 4


def other_state(sector: int, near: bool) -> int:
    """State index of seeing the other agent in ``sector`` (0..7, N clockwise), near or far."""
    return sector if near else 8 + sector


def wall_state(wall: int, near: bool) -> int:
    """State index of a wall (0..3 = N, E, S, W) within Vr, near or far."""
    return 16 + wall if near else 20 + wall


def sector_of(dx: float, dy: float) -> int:
    """The 45° sector (0 = N, clockwise) of the offset (dx, dy); sector k covers bearings
    [45k - 22.5°, 45k + 22.5°), so a bearing exactly on a boundary belongs to the sector
    clockwise of it.

    >>> sector_of(0.0, 1.0), sector_of(1.0, 1.0), sector_of(0.0, -1.0), sector_of(-1.0, 0.0)
    (0, 1, 4, 6)
    """
    return int((math.atan2(dx, dy) + _EIGHTH) // _QUARTER) % 8


_INPUTS: dict[int, tuple[int, ...]] = {}


def inputs_of(mask: int) -> tuple[int, ...]:
    """The sorted state indices set in an input mask (cached: masks repeat a lot).

    >>> inputs_of((1 << 3) | (1 << 16))
    (3, 16)
    """
    found = _INPUTS.get(mask)
    if found is None:
        found = tuple(i for i in range(N_STATES) if mask >> i & 1)
        _INPUTS[mask] = found
    return found


class Sensor:
    """Computes both agents' input masks from their centres (distances centre to centre for
    the other agent, centre to the wall line for walls; within means <= Vr)."""

    __slots__ = ("_arena", "_near", "_near2", "_vr", "_vr2")

    def __init__(self, params: WorldParams) -> None:
        self._arena = params.arena_size
        self._vr = params.vr
        self._vr2 = params.vr * params.vr
        self._near = params.near
        self._near2 = params.near * params.near

    def walls(self, x: float, y: float) -> int:
        """Mask of the walls within Vr of the point (x, y)."""
        # Unrolled (N, E, S, W): this runs twice per step and most points see no wall.
        vr, near, arena, mask = self._vr, self._near, self._arena, 0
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
        """(CA's input mask, EA's input mask, whether they see each other)."""
        ca_mask = self.walls(cx, cy)
        ea_mask = self.walls(ex, ey)
        dx = ex - cx
        dy = ey - cy
        d2 = dx * dx + dy * dy
        visible = d2 <= self._vr2
        if visible:
            sector = int((math.atan2(dx, dy) + _EIGHTH) // _QUARTER) % 8
            # The EA sees the CA in the opposite sector, by definition (no second atan2).
            far = 0 if d2 <= self._near2 else 8
            ca_mask |= 1 << (sector + far)
            ea_mask |= 1 << ((sector + 4) % 8 + far)
        if not ca_mask:
            ca_mask = 1 << NOTHING
        if not ea_mask:
            ea_mask = 1 << NOTHING
        return ca_mask, ea_mask, visible
