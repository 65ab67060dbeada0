"""One trial: the fixed-step loop of DESIGN §2 (sense, select, act, charge, events, reward,
end). The CA's policy comes in through the small ``Policy`` protocol, so the world never knows
how the CA learns."""

from __future__ import annotations

import functools
import random
from dataclasses import dataclass, field
from enum import IntEnum
from typing import Protocol

from sim.actions import N_ACTIONS, action_cost, velocity_table
from sim.escape import EscapeStrategy
from sim.params import WorldParams
from sim.sensing import Sensor, inputs_of
from sim.world import World

__all__ = ["Event", "Policy", "RandomPolicy", "Trajectory", "TrialResult", "run_trial"]


class Event(IntEnum):
    """The CA's reward events. Within a step they are reported in this order."""

    CAPTURE = 0
    DETECT = 1
    WALL_TOUCH = 2
    LOSE_SIGHT = 3

    @property
    def positive(self) -> bool:
        """Capture and detect earn the positive reward; the others the negative one."""
        return self in (Event.CAPTURE, Event.DETECT)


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
    """How a trial ended. ``events`` are the reward events as (step, event), in order."""

    success: bool
    steps: int
    energy_left: float
    wall_touches: int
    events: tuple[tuple[int, Event], ...]
    trajectory: Trajectory | None = None

    @property
    def positive_rewards(self) -> int:
        return sum(1 for _, e in self.events if e.positive)

    @property
    def negative_rewards(self) -> int:
        return sum(1 for _, e in self.events if not e.positive)


@dataclass(frozen=True)
class _Rules:
    """What a trial loop derives from the world's parameters: the same for every trial of a
    run, so it is built once per parameter set (``_rules``), not once per trial."""

    sensor: Sensor
    costs: tuple[float, ...]
    ca_velocity: tuple[tuple[float, float], ...]
    hold: int  # -1: never select for holding (hold_limit = 0)
    e_wall: float
    capture_events: tuple[Event, ...]
    see_events: tuple[Event, ...]
    lose_events: tuple[Event, ...]
    touch_event: bool


@functools.lru_cache(maxsize=32)
def _rules(params: WorldParams) -> _Rules:
    """The per-run tables for ``params`` (frozen, so it can key the cache)."""
    return _Rules(
        sensor=Sensor(params),
        costs=action_cost(params),
        ca_velocity=velocity_table(params.walk_speed, params.run_speed),
        hold=params.hold_limit if params.hold_limit > 0 else -1,
        e_wall=params.e_wall,
        capture_events=(Event.CAPTURE,) if params.reward_capture else (),
        see_events=(Event.DETECT,) if params.reward_detect else (),
        lose_events=(Event.LOSE_SIGHT,) if params.reward_lose_sight else (),
        touch_event=params.reward_wall_touch,
    )


def run_trial(
    params: WorldParams,
    policy: Policy,
    escape: EscapeStrategy,
    ea_rng: random.Random,
    *,
    record: bool = False,
) -> TrialResult:
    """Run one trial in a fresh world until the CA captures the EA or runs out of energy.

    The hot loop reads each body's position once per step and writes a velocity only when the
    action changed or a wall contact may have altered it (each pymunk access costs ~1.5 µs).
    """
    rules = _rules(params)
    world = World(params)
    space, ca_body, ea_body, log = world.space, world.ca, world.ea, world.log
    sensor, costs, hold, e_wall = rules.sensor, rules.costs, rules.hold, rules.e_wall
    ca_velocity = rules.ca_velocity
    ea_velocity = escape.velocity_table
    ea_moves = escape.uses_inputs
    capture_events, see_events = rules.capture_events, rules.see_events
    lose_events, touch_event = rules.lose_events, rules.touch_event

    energy = params.e_ca0
    cx, cy = params.ca_start
    ex, ey = params.ea_start
    ca_mask, ea_mask, visible = sensor.sense(cx, cy, ex, ey)
    prev_ca_mask = prev_ea_mask = -1  # the first step always selects
    ca_action = ea_action = 0  # both bodies start at rest, i.e. "stay"
    ca_held = ea_held = 0
    wall_touches = 0
    history: list[tuple[int, Event]] = []
    trajectory = Trajectory() if record else None
    if trajectory is not None:
        trajectory.add_state(cx, cy, ex, ey, energy)

    step = 0
    while True:
        step += 1
        # 1-2. Sense (masks from the last positions) and select. The CA block and the EA block
        # are deliberately the same code, one inline copy per agent: a shared helper would
        # cost a call per agent per step (the step-speed benchmark), and they differ in who
        # selects (policy / escape with its rng) and in the EA's "never moves" shortcut.
        ca_write = log.ca_dirty or log.ca_contacts > 0
        if ca_mask != prev_ca_mask or ca_held == hold:
            action = policy.select(inputs_of(ca_mask))
            ca_held = 0
            if action != ca_action:
                ca_action = action
                ca_write = True
        ca_held += 1
        prev_ca_mask = ca_mask
        if ea_moves:
            ea_write = log.ea_dirty or log.ea_contacts > 0
            if ea_mask != prev_ea_mask or ea_held == hold:
                action = escape.select(inputs_of(ea_mask), ea_rng)
                ea_held = 0
                if action != ea_action:
                    ea_action = action
                    ea_write = True
            ea_held += 1
            prev_ea_mask = ea_mask
            if ea_write:
                ea_body.velocity = ea_velocity[ea_action]
            log.ea_dirty = False
        # 3. Act.
        if ca_write:
            ca_body.velocity = ca_velocity[ca_action]
        log.ca_dirty = False
        space.step(1.0)
        cx, cy = ca_body.position
        if ea_moves:
            ex, ey = ea_body.position
        # 4. Charge: the action's cost, plus E_- while touching a wall; never below 0.
        cost = costs[ca_action] + e_wall if log.ca_contacts > 0 else costs[ca_action]
        energy = energy - cost if energy > cost else 0.0
        # 5. Events: contacts from the callbacks, detect / lose sight from visibility.
        ca_mask, ea_mask, now_visible = sensor.sense(cx, cy, ex, ey)
        captured = log.captured
        touches = log.wall_touches
        events: tuple[Event, ...] = ()
        if captured or touches or now_visible != visible:
            if captured:
                events += capture_events
            if now_visible and not visible:
                events += see_events
            if touches:
                wall_touches += touches
                if touch_event:
                    events += (Event.WALL_TOUCH,) * touches
                log.wall_touches = 0
            if visible and not now_visible:
                events += lose_events
            visible = now_visible
        # 6. Reward: one call with all of this step's events.
        if events:
            policy.reward(events)
            history.extend((step, e) for e in events)
        if trajectory is not None:
            trajectory.add_state(cx, cy, ex, ey, energy)
            trajectory.ca_action.append(ca_action)
            trajectory.ea_action.append(ea_action if ea_moves else 0)
            trajectory.ca_inputs.append(prev_ca_mask)
            trajectory.events.append(events)
            trajectory.wall_touches.append(touches)
        # 7. End: a capture wins even when the energy ran out in the same step.
        if captured or energy <= 0.0:
            if trajectory is not None:
                trajectory.captured = captured
            return TrialResult(
                success=captured,
                steps=step,
                energy_left=energy,
                wall_touches=wall_touches,
                events=tuple(history),
                trajectory=trajectory,
            )
