"""One trial: ``run_trial`` drives the trial kernel (``sim.kernel``, docs/design.md §2's step rules)
with the CA's policy, which comes in through the small ``Policy`` protocol, so the world never
knows how the CA learns; the results and the recorded trajectory."""

from __future__ import annotations

import random
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any, Protocol

from sim.actions import N_ACTIONS, STAY
from sim.escape import EscapeStrategy
from sim.kernel import (
    Event,
    SegmentCheckError,
    TrialKernel,
    TrialRules,
    prepare,
    trial_rules,
)
from sim.params import WorldParams
from sim.sensing import inputs_of
from sim.world import Starts, World

__all__ = [
    "Event",
    "Policy",
    "RandomPolicy",
    "SegmentCheckError",
    "Trajectory",
    "TrialResult",
    "prepare",
    "run_trial",
    "trial_rules",
]


class Policy(Protocol):
    """The CA's side of the trial loop."""

    def select(self, inputs: tuple[int, ...]) -> int:
        """Pick an action (0..16) for the current inputs (sorted state indices)."""
        ...

    def reward(self, events: tuple[Event, ...]) -> None:
        """Receive the reward events of one step (called once per step that has any)."""
        ...


class RandomPolicy:
    """A CA that picks uniformly among the 17 actions whenever the loop asks (benchmarks,
    tests, a baseline)."""

    def __init__(self, rng: random.Random) -> None:
        self.rng = rng

    def select(self, inputs: tuple[int, ...]) -> int:
        return self.rng.randrange(N_ACTIONS)

    def reward(self, events: tuple[Event, ...]) -> None:
        pass


@dataclass
class Trajectory:
    """Everything a renderer or an analysis needs, step by step. Positions and energy have
    one entry more than the steps: index 0 is the start, index t the state after step t.
    Actions, inputs (bit masks, see ``sim.sensing.inputs_of``), reward events and wall
    touches (new CA-wall contacts, counted whether or not they are rewarded) are per step."""

    ca_x: list[float] = field(default_factory=list)
    ca_y: list[float] = field(default_factory=list)
    ea_x: list[float] = field(default_factory=list)
    ea_y: list[float] = field(default_factory=list)
    energy: list[float] = field(default_factory=list)
    ca_action: list[int] = field(default_factory=list)
    ea_action: list[int] = field(default_factory=list)
    ca_inputs: list[int] = field(default_factory=list)
    events: list[tuple[Event, ...]] = field(default_factory=list)
    wall_touches: list[int] = field(default_factory=list)
    captured: bool = False

    @property
    def steps(self) -> int:
        return len(self.ca_action)

    def head(self, steps: int) -> Trajectory:
        """The first ``steps`` steps of this trajectory (its start state included)."""
        per_state = {f: getattr(self, f)[: steps + 1]
                     for f in ("ca_x", "ca_y", "ea_x", "ea_y", "energy")}
        per_step = {f: getattr(self, f)[:steps] for f in
                    ("ca_action", "ea_action", "ca_inputs", "events", "wall_touches")}
        return Trajectory(**per_state, **per_step,
                          captured=self.captured and steps >= self.steps)

    def add_state(self, cx: float, cy: float, ex: float, ey: float, energy: float) -> None:
        """Append both positions and the energy (the start, or the state after a step)."""
        self.ca_x.append(cx)
        self.ca_y.append(cy)
        self.ea_x.append(ex)
        self.ea_y.append(ey)
        self.energy.append(energy)


@dataclass(frozen=True)
class TrialResult:
    """How a trial ended. ``events`` are the reward events as (step, event), in order;
    ``first_seen`` the step at which the CA first had the EA within Vr (0: at the start; -1:
    never), whatever the rewards (the phase breakdown's detection)."""

    success: bool
    steps: int
    energy_left: float
    wall_touches: int
    events: tuple[tuple[int, Event], ...]
    trajectory: Trajectory | None = None
    first_seen: int = -1

    @property
    def positive_rewards(self) -> int:
        return sum(1 for _, e in self.events if e.positive)

    @property
    def negative_rewards(self) -> int:
        return sum(1 for _, e in self.events if not e.positive)


#: Runs an iterator to its end, keeping nothing.
_consume: Callable[[Iterable[Any]], None] = deque(maxlen=0).extend


def run_trial(
    params: WorldParams,
    policy: Policy,
    escape: EscapeStrategy,
    ea_rng: random.Random,
    *,
    record: bool = False,
    segments: bool = True,
    check_segments: bool = False,
    rules: TrialRules | None = None,
    world: World | None = None,
    starts: Starts | None = None,
) -> TrialResult:
    """Run one trial until the CA captures the EA or runs out of energy.

    The trial kernel (``sim.kernel.TrialKernel``) plays it, calling ``policy.select`` when
    docs/design.md §2 says the CA selects and ``policy.reward`` at every step with reward events.
    Unless ``segments`` is False (or an agent selects at every step: a hold limit of 1,
    ``random_redraw = "every_step"``), runs of steps certain to change no input, begin or end
    no contact and not end the trial run as bare ``space.step`` calls (``sim.segments``); the
    result is the same, float for float, as with ``segments=False`` (every step in full).
    ``record=True`` plays step by step and records every step (``TrialResult.trajectory``).
    With ``check_segments`` every step of a segment is sensed anyway and the first input,
    contact, velocity or energy that differs from the plan raises ``SegmentCheckError``.

    ``rules`` are the per-run tables (default ``trial_rules(params)``; ``prepare`` builds
    others, e.g. with another sensor layout); ``world`` the world to play in, at its start
    (fresh or just reset; by default a reset world of an earlier trial, or a new one) with
    the bodies at ``starts`` ((CA, EA) centres; default: the params' fixed starts; a random
    start is the caller's draw, ``sim.starts.trial_starts``).
    """
    if rules is None:
        rules = trial_rules(params)
    if world is None:
        world = played = rules.world(starts)
    else:
        played = None
    kernel = TrialKernel(rules, world, escape, ea_rng)
    trajectory = None
    if record:
        trajectory = _recorded(kernel, policy)
    else:
        # With an agent that selects at every step (hold limit 1, or an EA that redraws every
        # step) a segment is at most one step: its plan costs more than the step it saves
        # (benchmarks/step_speed.py --readings), so such a trial runs step by step (the
        # same trial).
        single = rules.hold == 1 or (escape.uses_inputs and escape.selects_every_step)
        _consume(kernel.play(policy.select, policy.reward, segments=segments and not single,
                             check=check_segments))
    if played is not None:
        rules.idle_worlds.append(played)
    return TrialResult(success=kernel.captured, steps=kernel.steps, energy_left=kernel.energy,
                       wall_touches=kernel.wall_touches, events=tuple(kernel.history),
                       first_seen=kernel.first_seen,
                       trajectory=trajectory)


def _recorded(kernel: TrialKernel, policy: Policy) -> Trajectory:
    """Drive ``kernel`` one step at a time with ``policy`` and record every step."""
    trajectory = Trajectory()
    trajectory.add_state(kernel.cx, kernel.cy, kernel.ex, kernel.ey, kernel.energy)
    pending: list[Event] = []
    game = kernel.play(None, pending.extend, segments=False)
    next(game)
    action = STAY
    while not kernel.done:
        if kernel.ca_must_select:
            action = policy.select(inputs_of(kernel.ca_inputs))
        inputs, touches = kernel.ca_inputs, kernel.wall_touches
        pending.clear()
        game.send((action, -1, kernel.steps + 1))
        events = tuple(pending)
        if events:
            policy.reward(events)
        trajectory.add_state(kernel.cx, kernel.cy, kernel.ex, kernel.ey, kernel.energy)
        trajectory.ca_action.append(kernel.ca_action)
        trajectory.ea_action.append(kernel.ea_action)
        trajectory.ca_inputs.append(inputs)
        trajectory.events.append(events)
        trajectory.wall_touches.append(kernel.wall_touches - touches)
    trajectory.captured = kernel.captured
    return trajectory
