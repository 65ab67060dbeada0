"""The 17 actions (paper: stay, or move at low or high speed in 8 directions) and the
fixed-step controller's mapping from an action to a velocity and an energy cost."""

from __future__ import annotations

import math
from enum import IntEnum

from sim.params import WorldParams

__all__ = [
    "ACTION_NAMES",
    "DIRECTIONS",
    "N_ACTIONS",
    "STAY",
    "Gait",
    "action_cost",
    "action_gait",
    "move_action",
    "velocity_table",
]

#: The 8 compass directions, clockwise from north; index d is used by actions and sensor sectors.
DIRECTIONS: tuple[str, ...] = ("N", "NE", "E", "SE", "S", "SW", "W", "NW")

N_ACTIONS = 17
#: Action 0 is "stay"; 1..8 walk N..NW; 9..16 run N..NW.
STAY = 0


class Gait(IntEnum):
    """How an action moves: the speed class that also decides its energy cost."""

    STAY = 0
    WALK = 1
    RUN = 2


ACTION_NAMES: tuple[str, ...] = (
    "stay",
    *(f"walk_{d}" for d in DIRECTIONS),
    *(f"run_{d}" for d in DIRECTIONS),
)

# Unit vectors of the 8 directions (x east, y north); diagonals have the same speed.
_UNIT: tuple[tuple[float, float], ...] = tuple(
    (math.sin(math.radians(45 * d)), math.cos(math.radians(45 * d))) for d in range(8)
)


def move_action(gait: Gait, direction: int) -> int:
    """The action index of moving with ``gait`` (WALK or RUN) towards ``direction`` (0..7)."""
    if gait is Gait.STAY:
        return STAY
    return 1 + (gait - 1) * 8 + direction % 8


def action_gait(action: int) -> Gait:
    """STAY, WALK or RUN for an action index."""
    if action == STAY:
        return Gait.STAY
    return Gait.WALK if action <= 8 else Gait.RUN


def velocity_table(walk_speed: float, run_speed: float) -> tuple[tuple[float, float], ...]:
    """Velocity (units per step) of each of the 17 actions."""
    table = [(0.0, 0.0)]
    for speed in (walk_speed, run_speed):
        table.extend((speed * ux, speed * uy) for ux, uy in _UNIT)
    return tuple(table)


def action_cost(params: WorldParams) -> tuple[float, ...]:
    """The CA's energy cost per step of each action (E_tired, E_walk, E_run); walls extra."""
    by_gait = {Gait.STAY: params.e_tired, Gait.WALK: params.e_walk, Gait.RUN: params.e_run}
    return tuple(by_gait[action_gait(a)] for a in range(N_ACTIONS))
