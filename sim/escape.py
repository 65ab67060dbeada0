"""The escaping agent's strategies (paper §3: (a) does not move, (b) escapes from the CA when it
detects it, (c) acts randomly), behind one small interface so a user can add another."""

from __future__ import annotations

import functools
import math
import random
from abc import ABC, abstractmethod
from bisect import bisect_right
from itertools import accumulate
from typing import ClassVar

from sim.actions import DIRECTIONS, N_ACTIONS, STAY, Gait, move_action, velocity_table
from sim.params import WorldParams
from sim.sensing import layout_of

__all__ = [
    "ESCAPE_STRATEGIES",
    "EscapeStrategy",
    "Flee",
    "RandomMoves",
    "Static",
    "all17_weights",
    "away_direction",
    "make_escape_strategy",
    "roulette_strengths",
]


class EscapeStrategy(ABC):
    """How the EA acts. Like the CA it selects only when its inputs change (or its hold limit
    is reached) and keeps its action otherwise; the trial loop decides when."""

    #: Whether the strategy looks at its inputs at all; a strategy that never does lets the
    #: trial loop skip the EA entirely (it never moves).
    uses_inputs: ClassVar[bool] = True
    #: Whether it selects at every step, whatever its inputs and hold count (the trial loop
    #: then gives it a hold limit of 1 step).
    selects_every_step: bool = False

    def __init__(self, params: WorldParams) -> None:
        self.params = params

    @abstractmethod
    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        """The EA's action (0..16) for its current inputs (state indices, see sim.sensing)."""

    def velocities(self) -> tuple[tuple[float, float], ...]:
        """Velocity of each action for this EA; by default the world's walk and run speeds."""
        return velocity_table(self.params.walk_speed, self.params.run_speed)

    @functools.cached_property
    def velocity_table(self) -> tuple[tuple[float, float], ...]:
        """``velocities()``, computed once per strategy (a run builds its strategy once and
        the trial loop reads this every trial)."""
        return self.velocities()


class Static(EscapeStrategy):
    """Task (a): the EA never moves."""

    uses_inputs = False

    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        return STAY


#: cos of the angle between two of the 8 directions k = 0..4 eighths of a turn apart, exact
#: at 90 and 180 degrees (so a move straight at the CA has weight 1 + cos = 0 exactly).
_COS_EIGHTHS = (1.0, math.sqrt(0.5), 0.0, -math.sqrt(0.5), -1.0)


def all17_weights(away: int) -> tuple[float, ...]:
    """``all17``'s roulette weight of each of the 17 actions when straight away from the CA is
    direction ``away`` (0..7): stay 1; walking or running in direction d, 1 + cos of the angle
    between d and ``away``. They sum to 17.

    >>> [round(w, 3) for w in all17_weights(2)[:9]]  # stay, walk N..NW; away = E
    [1.0, 1.0, 1.707, 2.0, 1.707, 1.0, 0.293, 0.0, 0.293]
    """
    moves = [1.0 + _COS_EIGHTHS[min((d - away) % 8, (away - d) % 8)] for d in range(8)]
    return (1.0, *moves, *moves)


def away_direction(sector: int, sectors: int) -> int:
    """The move direction (0..7 = N, NE, ..., NW) nearest straight away from the CA when the
    EA sees it in ``sector`` of a layout's ``sectors``: with 8 sectors the opposite one; with
    16 (``other16``) a bearing halfway between two move directions goes to the one clockwise
    of it, as a bearing on a sector boundary belongs to the sector clockwise of it.

    >>> [away_direction(s, 8) for s in (0, 2)], [away_direction(s, 16) for s in (0, 1, 2, 15)]
    ([4, 6], [4, 5, 5, 4])
    """
    a = (sector + sectors // 2) % sectors
    return (16 * a + sectors) // (2 * sectors) % 8


def roulette_strengths(params: WorldParams) -> tuple[tuple[float, ...], ...]:
    """``roulette``'s fixed strength table (issue 26, reading 2): per input of the configured
    layout, the strength of each of the 17 actions. An other-agent input's pairs are
    ``all17_weights`` of the move direction straight away from the CA (``away_direction``);
    a wall input's (its name ends in the wall's side or ray direction) are ``all17_weights``
    of the direction straight away from that wall (a diagonal ray's: the opposite diagonal);
    near and far alike; ``nothing``'s only pair is stay, strength 1. Each input's pairs sum to
    17 (nothing's to 1), so every sensed thing weighs the same in the roulette.

    >>> row = roulette_strengths(WorldParams())[16]  # wall_near_N: away = S
    >>> [round(w, 3) for w in row[:9]]
    [1.0, 0.0, 0.293, 1.0, 1.707, 2.0, 1.707, 1.0, 0.293]
    """
    layout = layout_of(params)
    sectors = layout.other_sectors()
    rows: list[tuple[float, ...]] = []
    for i, name in enumerate(layout.state_names):
        side = name.rpartition("_")[2]
        if sectors[i] >= 0:
            rows.append(all17_weights(away_direction(sectors[i], layout.sectors)))
        elif name.startswith("wall") and side in DIRECTIONS:
            rows.append(all17_weights((DIRECTIONS.index(side) + 4) % 8))
        else:
            rows.append((1.0,) + (0.0,) * (N_ACTIONS - 1))
    return tuple(rows)


class Flee(EscapeStrategy):
    """Task (b): when the CA is within Vr (the EA has an other-agent input), flee; otherwise
    stay. ``sim.flee_mode`` says how:

    - ``away3``: walk straight away from the CA or in one of the two neighbouring directions,
      by roulette with ``flee_weights``, at ``flee_speed``;
    - ``all17``: any of the 17 actions by roulette with ``all17_weights`` (stay and moves
      towards the CA included), walking at ``flee_speed`` and running at twice it;
    - ``roulette``: the paper's roulette over the (input, action) pairs of all its current
      inputs, walls included, by the fixed ``roulette_strengths``, walking at ``flee_speed``
      and running at twice it.

    "Straight away" is the move direction nearest the opposite of the CA's bearing
    (``away_direction``: with 8 sectors, the opposite sector)."""

    def __init__(self, params: WorldParams) -> None:
        super().__init__(params)
        layout = layout_of(params)
        if layout.sectors == 0:
            raise ValueError(f"sim.sensor_layout = {params.sensor_layout!r} senses no "
                             "direction: the fleeing EA needs the CA's bearing")
        #: Per input: the direction straight away from the CA it signals, or -1.
        self._away = tuple(-1 if s < 0 else away_direction(s, layout.sectors)
                           for s in layout.other_sectors())
        self._all17 = params.flee_mode in ("all17", "roulette")
        self._roulette = params.flee_mode == "roulette"
        self._strengths = roulette_strengths(params) if self._roulette else ()
        #: roulette: per input tuple, the cumulative strengths of the 17 actions.
        self._sums: dict[tuple[int, ...], tuple[float, ...]] = {}
        straight, left, right = params.flee_weights
        self._cumulative = (straight, straight + left, straight + left + right)
        #: away3: the walk towards each direction (move_action's, looked up: it runs at every
        #: selection of task (b)).
        self._walks = tuple(move_action(Gait.WALK, d) for d in range(8))
        #: all17: per away direction, the cumulative weights of the 17 actions.
        self._tables = tuple(tuple(accumulate(all17_weights(a))) for a in range(8))

    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        away_of = self._away
        for state in inputs:
            away = away_of[state]
            if away >= 0:  # the CA is seen: flee
                if self._roulette:
                    table = self._sums.get(inputs) or self._sum(inputs)
                    return bisect_right(table, rng.random() * table[-1], 0, N_ACTIONS - 1)
                if self._all17:
                    table = self._tables[away]
                    # hi: a product rounded up to the total still picks an action.
                    return bisect_right(table, rng.random() * table[-1], 0, N_ACTIONS - 1)
                cumulative, walks = self._cumulative, self._walks
                pick = rng.random() * cumulative[2]
                if pick < cumulative[0]:
                    return walks[away]
                if pick < cumulative[1]:
                    return walks[(away - 1) % 8]
                return walks[(away + 1) % 8]
        return STAY

    def _sum(self, inputs: tuple[int, ...]) -> tuple[float, ...]:
        """roulette: the cumulative strengths of the 17 actions over every pair whose state
        is one of ``inputs`` (cached)."""
        rows = [self._strengths[i] for i in inputs]
        table = tuple(accumulate(sum(row[a] for row in rows) for a in range(N_ACTIONS)))
        self._sums[inputs] = table
        return table

    def velocities(self) -> tuple[tuple[float, float], ...]:
        speed = self.params.flee_speed
        if self._all17:
            return velocity_table(speed, 2 * speed)
        return velocity_table(speed, speed)


class RandomMoves(EscapeStrategy):
    """Task (c): one of its actions uniformly, whenever it selects: by
    ``sim.random_redraw``, when its inputs change or its hold limit is reached (``on_change``,
    the paper's rule for every agent) or at every step (``every_step``). Its actions
    (``sim.random_actions``): all 17, or stay and the 8 walks (``walk9``; actions 0..8); its
    speeds (``sim.random_speed``): the CA's, or the flee EA's (flee_speed, running at twice
    it)."""

    def __init__(self, params: WorldParams) -> None:
        super().__init__(params)
        self.selects_every_step = params.random_redraw == "every_step"
        if params.random_actions == "walk9":
            # An instance attribute, so the default's select stays the constant-range one
            # (it runs at every selection of task (c): STYLE habit 4).
            self.select = self._select_walk9  # type: ignore[method-assign]

    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        return rng.randrange(N_ACTIONS)

    def _select_walk9(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        return rng.randrange(9)  # stay and the 8 walks (actions 0..8)

    def velocities(self) -> tuple[tuple[float, float], ...]:
        if self.params.random_speed == "flee":
            return velocity_table(self.params.flee_speed, 2 * self.params.flee_speed)
        return super().velocities()


#: The strategies by name; add yours here (or pass an instance to the trial loop).
ESCAPE_STRATEGIES: dict[str, type[EscapeStrategy]] = {
    "static": Static,
    "flee": Flee,
    "random": RandomMoves,
}


def make_escape_strategy(name: str, params: WorldParams) -> EscapeStrategy:
    """Build the named strategy; ValueError names the ones that exist."""
    try:
        cls = ESCAPE_STRATEGIES[name]
    except KeyError:
        raise ValueError(
            f"unknown EA strategy {name!r}: choose one of {', '.join(ESCAPE_STRATEGIES)}"
        ) from None
    return cls(params)
