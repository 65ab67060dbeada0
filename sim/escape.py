"""The escaping agent's strategies (paper §3: (a) does not move, (b) escapes from the CA when it
detects it, (c) acts randomly), behind one small interface so a user can add another."""

from __future__ import annotations

import functools
import random
from abc import ABC, abstractmethod
from typing import ClassVar

from sim.actions import N_ACTIONS, STAY, Gait, move_action, velocity_table
from sim.params import WorldParams

__all__ = [
    "ESCAPE_STRATEGIES",
    "EscapeStrategy",
    "Flee",
    "RandomMoves",
    "Static",
    "make_escape_strategy",
]


class EscapeStrategy(ABC):
    """How the EA acts. Like the CA it selects only when its inputs change (or its hold limit
    is reached) and keeps its action otherwise; the trial loop decides when."""

    #: Whether the strategy looks at its inputs at all; a strategy that never does lets the
    #: trial loop skip the EA entirely (it never moves).
    uses_inputs: ClassVar[bool] = True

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


class Flee(EscapeStrategy):
    """Task (b): when the CA is within Vr, move away from it at ``flee_speed``: straight away or
    one of the two neighbouring directions, by roulette with ``flee_weights``; otherwise stay."""

    def __init__(self, params: WorldParams) -> None:
        super().__init__(params)
        straight, left, right = params.flee_weights
        self._cumulative = (straight, straight + left, straight + left + right)

    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        for state in inputs:
            if state < 16:  # the CA seen in sector state % 8
                away = (state % 8 + 4) % 8
                pick = rng.random() * self._cumulative[2]
                if pick < self._cumulative[0]:
                    return move_action(Gait.WALK, away)
                if pick < self._cumulative[1]:
                    return move_action(Gait.WALK, away - 1)
                return move_action(Gait.WALK, away + 1)
        return STAY

    def velocities(self) -> tuple[tuple[float, float], ...]:
        speed = self.params.flee_speed
        return velocity_table(speed, speed)


class RandomMoves(EscapeStrategy):
    """Task (c): on every change of its inputs, one of the 17 actions uniformly."""

    def select(self, inputs: tuple[int, ...], rng: random.Random) -> int:
        return rng.randrange(N_ACTIONS)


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
