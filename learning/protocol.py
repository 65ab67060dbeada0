"""The ``Learner`` protocol: everything the trial loop, the Bayesian-network improvement, the
output files and a forked run need from the chasing agent's learner (docs/design.md §7). Profit
sharing, Q-learning and SARSA implement it; so can a user's own class."""

from __future__ import annotations

from collections.abc import Iterable
from enum import StrEnum
from typing import Any, Protocol, runtime_checkable

import numpy as np

from sim import N_ACTIONS, N_STATES, Event

__all__ = ["LEARNER_METHODS", "Learner", "Mode", "Pair", "check_mode", "check_pairs"]

#: A state-action pair: (state index 0..24, action index 0..16).
Pair = tuple[int, int]


class Mode(StrEnum):
    """How a learner selects, and whether it learns.

    - ``learn``: explore and learn (the default; every run trains in this mode);
    - ``greedy``: the best action of the current inputs, no learning, no random draws
      (ties: the first pair in input order, then action order), to evaluate a policy;
    - ``sample``: select as in ``learn`` (roulette, softmax...) but learn nothing.

    In ``greedy`` and ``sample`` the learner's tables, counters and schedules stay as they
    are, so switching back to ``learn`` resumes where learning stopped (``sample`` does draw
    from the learner's random stream).
    """

    LEARN = "learn"
    GREEDY = "greedy"
    SAMPLE = "sample"


#: The methods a learner class must have (``learning.registry`` checks them up front).
LEARNER_METHODS: tuple[str, ...] = (
    "select", "reward", "begin_trial", "end_trial", "boost", "value_table", "to_state",
    "from_state", "set_mode",
)


@runtime_checkable
class Learner(Protocol):
    """The chasing agent's learner.

    The trial loop (``sim.run_trial``, which sees only ``select`` and ``reward``: the
    ``sim.Policy`` protocol) is driven as::

        learner.begin_trial()
        result = run_trial(world_params, learner, escape, ea_rng)
        learner.end_trial(result.success)

    A trial ends either by capture (``success`` True: terminal) or because the CA's energy ran
    out (``success`` False: a time limit, since energy is not among the inputs).

    Attributes
    ----------
    value_name:
        What ``value_table`` holds, for file headers and figures: "strength", "Q", ...
    last_pair:
        The (state, action) pair the last ``select`` chose: the input whose value the choice
        came from and the action. The sample memory records it (``learning.SampleRecorder``).
    mode:
        The current ``Mode``.
    """

    value_name: str
    last_pair: Pair

    @property
    def mode(self) -> Mode:
        """The current ``Mode``."""
        ...

    def select(self, inputs: tuple[int, ...]) -> int:
        """The action (0..16) for the current inputs (sorted state indices, at least one);
        sets ``last_pair``. Called on a change of inputs, at the hold limit and at the first
        step of a trial."""
        ...

    def reward(self, events: tuple[Event, ...]) -> None:
        """The reward events of one step (called once per step that has any)."""
        ...

    def begin_trial(self) -> None:
        """A trial starts (a fresh world, the same learner)."""
        ...

    def end_trial(self, success: bool) -> None:
        """The trial ended: by capture when ``success``, else by exhausted energy."""
        ...

    def boost(self, pairs: Iterable[Pair]) -> None:
        """The BN improvement (paper eq. 5): raise the selection rate of each pair, by an
        amount the learner defines (profit sharing: ``S += r_im``). Out-of-range pairs are a
        ValueError naming ``pairs`` (see ``check_pairs``)."""
        ...

    def value_table(self) -> np.ndarray:
        """The learner's value per state and action, a new (25, 17) float array."""
        ...

    def to_state(self) -> dict[str, Any]:
        """Everything that decides the learner's future, its random stream included, as
        plain picklable data that shares nothing with the learner."""
        ...

    def from_state(self, state: dict[str, Any]) -> None:
        """Restore a ``to_state`` (of a learner built with the same parameters): from here on
        the learner behaves exactly as the one that gave the state."""
        ...

    def set_mode(self, mode: Mode | str) -> None:
        """Switch between learning and evaluation (``Mode``)."""
        ...


def check_pairs(pairs: Iterable[Pair], name: str = "pairs") -> list[Pair]:
    """``pairs`` as a list of (state, action) int tuples, each in range, or a ValueError
    naming ``name`` (checked before anything is changed).

    >>> check_pairs([(24, 16), [0, 0]])
    [(24, 16), (0, 0)]
    >>> check_pairs([(-1, 0)])
    Traceback (most recent call last):
    ...
    ValueError: pairs[0] = (-1, 0): must be (state 0..24, action 0..16)
    """
    checked: list[Pair] = []
    for i, pair in enumerate(pairs):
        ok = isinstance(pair, (tuple, list)) and len(pair) == 2 and all(
            isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in pair)
        if not ok or not (0 <= pair[0] < N_STATES and 0 <= pair[1] < N_ACTIONS):
            raise ValueError(f"{name}[{i}] = {pair!r}: must be (state 0..{N_STATES - 1}, "
                             f"action 0..{N_ACTIONS - 1})")
        checked.append((int(pair[0]), int(pair[1])))
    return checked


def check_mode(mode: Any) -> Mode:
    """``mode`` as a ``Mode``, or a ValueError naming it.

    >>> check_mode("greedy")
    <Mode.GREEDY: 'greedy'>
    """
    try:
        return Mode(mode)
    except ValueError:
        allowed = ", ".join(m.value for m in Mode)
        raise ValueError(f"mode = {mode!r}: must be one of {allowed}") from None
