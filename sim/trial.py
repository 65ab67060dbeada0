"""One trial: the fixed-step loop of DESIGN §2 (sense, select, act, charge, events, reward,
end). The CA's policy comes in through the small ``Policy`` protocol, so the world never knows
how the CA learns."""

from __future__ import annotations

import functools
import random
from collections import deque
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from enum import IntEnum
from functools import reduce
from itertools import repeat
from operator import sub
from typing import Any, Protocol

import pymunk

from sim.actions import N_ACTIONS, action_cost, velocity_table
from sim.escape import EscapeStrategy
from sim.params import WorldParams
from sim.segments import MAX_SEGMENT, SegmentPlanner
from sim.sensing import Sensor, SensorLayout, inputs_of
from sim.world import World

__all__ = [
    "Event",
    "Policy",
    "RandomPolicy",
    "SegmentCheckError",
    "Trajectory",
    "TrialResult",
    "prepare",
    "run_trial",
]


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
    planner: SegmentPlanner
    costs: tuple[float, ...]
    ca_velocity: tuple[tuple[float, float], ...]
    hold: int  # -1: never select for holding (hold_limit = 0)
    e_wall: float
    #: The energy and every cost are integers below 2**53: the energy stays an integer and
    #: ``energy - k * cost`` is the same float as k subtractions (all of them exact).
    integral_energy: bool
    capture_events: tuple[Event, ...]
    see_events: tuple[Event, ...]
    lose_events: tuple[Event, ...]
    touch_event: bool
    #: Worlds of finished trials, to be reset and reused (``World.reset``): a new World
    #: costs ~150 µs, a reset one ~40. A stack, so threads never share a world.
    idle_worlds: list[World] = field(default_factory=list, compare=False, repr=False)

    def take_world(self, params: WorldParams) -> World:
        """An idle world reset, or a new one. Worlds made before a test replaced
        ``sim.trial.World`` or ``pymunk.Space`` are dropped, not reused."""
        idle = self.idle_worlds
        while idle:
            world = idle.pop()
            if type(world) is World and type(world.space) is pymunk.Space:
                world.reset()
                return world
        return World(params)


def prepare(params: WorldParams, layout: SensorLayout | None = None) -> _Rules:
    """The per-run tables for ``params`` and a sensor layout (by default the configured one,
    ``params.sensor_layout``)."""
    sensor = Sensor(params, layout)
    energies = (params.e_ca0, params.e_run, params.e_walk, params.e_tired, params.e_wall)
    return _Rules(
        sensor=sensor,
        planner=SegmentPlanner(params, sensor.layout),
        costs=action_cost(params),
        ca_velocity=velocity_table(params.walk_speed, params.run_speed),
        hold=params.hold_limit if params.hold_limit > 0 else -1,
        e_wall=params.e_wall,
        integral_energy=all(e.is_integer() and 0 <= e < 2.0**53 for e in energies),
        capture_events=(Event.CAPTURE,) if params.reward_capture else (),
        see_events=(Event.DETECT,) if params.reward_detect else (),
        lose_events=(Event.LOSE_SIGHT,) if params.reward_lose_sight else (),
        touch_event=params.reward_wall_touch,
    )


@functools.lru_cache(maxsize=32)
def _rules(params: WorldParams) -> _Rules:
    """``prepare(params)``, once per parameter set (frozen, so it can key the cache)."""
    return prepare(params)


#: Runs an iterator to its end, keeping nothing.
_consume: Callable[[Iterable[Any]], None] = deque(maxlen=0).extend


class SegmentCheckError(AssertionError):
    """A step inside a segment changed something the segment planner promised it would not
    (raised only in the check mode, ``run_trial(..., check_segments=True)``)."""


def run_trial(
    params: WorldParams,
    policy: Policy,
    escape: EscapeStrategy,
    ea_rng: random.Random,
    *,
    record: bool = False,
    segments: bool = True,
    check_segments: bool = False,
) -> TrialResult:
    """Run one trial in a fresh world (or a reset one: the same) until the CA captures the
    EA or runs out of energy.

    Each step selects as DESIGN §2 says. Then, unless ``segments`` is False (or an agent
    selects at every step: a hold limit of 1, ``random_redraw = "every_step"``), when no contact
    is in force the segment planner (``sim.segments``) gives the number of steps, this one
    included, certain to change no input, begin or end no contact and not end the trial;
    those run as bare ``space.step`` calls up to the next hold limit, with the energy
    charged as step by step. Every other step runs in full (step, read, charge, sense,
    events, reward, end). The result is the same, float for float, as with
    ``segments=False`` (the step-by-step loop, the reference; ``record=True`` uses it too,
    to record every step); docs/segments.md says why. With ``check_segments`` every step
    of a segment is sensed anyway and the first input, contact, velocity or energy that
    differs from the plan raises ``SegmentCheckError``.
    """
    rules = _rules(params)
    # With an agent that selects at every step (hold limit 1, or an EA that redraws every
    # step) a segment is at most one step: its plan costs more than the step it saves
    # (benchmarks/step_speed.py --readings), so such a trial runs step by step (the
    # reference loop: the same trial). The tests drive ``_run`` to check those segments too.
    single = rules.hold == 1 or (escape.uses_inputs and escape.selects_every_step)
    return _run(rules, params, policy, escape, ea_rng, record=record,
                segments=segments and not record and not single, check=check_segments)


def _run(
    rules: _Rules,
    params: WorldParams,
    policy: Policy,
    escape: EscapeStrategy,
    ea_rng: random.Random,
    *,
    record: bool,
    segments: bool,
    check: bool,
) -> TrialResult:
    """``run_trial`` with its tables given (tests pass other sensor layouts this way)."""
    world = rules.take_world(params)
    space, log = world.space, world.log
    sensor, costs, hold, e_wall = rules.sensor, rules.costs, rules.hold, rules.e_wall
    # An EA that selects at every step has a hold limit of one step.
    ea_hold = 1 if escape.selects_every_step else hold
    ea_moves = escape.uses_inputs
    ca_velocity = rules.ca_velocity
    ea_velocity = escape.velocity_table
    capture_events, see_events = rules.capture_events, rules.see_events
    lose_events, touch_event = rules.lose_events, rules.touch_event
    plan = rules.planner.plan
    integral_energy = rules.integral_energy
    raw = world.raw()
    raw_step, handle, position, set_velocity = raw.step, raw.space, raw.position, raw.set_velocity
    ca_handle, ea_handle = raw.ca, raw.ea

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
    # Segments. ``window``: steps from the current one on that the last plan certified at
    # the current velocities (0: none, or void since). ``fresh``: (cx, cy, ex, ey) are the
    # bodies' positions now (no bare step since they were read).
    window = 0
    fresh = True
    ran_out = False  # the last window ended by its own bound, not by a hold limit
    seg_cost = 0.0
    ca_v = ea_v = (0.0, 0.0)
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
        ea_write = False
        if ea_moves:
            ea_write = log.ea_dirty or log.ea_contacts > 0
            if ea_mask != prev_ea_mask or ea_held == ea_hold:
                action = escape.select(inputs_of(ea_mask), ea_rng)
                ea_held = 0
                if action != ea_action:
                    ea_action = action
                    ea_write = True
            ea_held += 1
            prev_ea_mask = ea_mask
        if ca_write or ea_write:
            window = 0  # new velocities: the plan is void
            ran_out = False
        # Plan a segment from here, at this step's velocities: the steps, this one included,
        # in which the loop below would only step and charge. The velocities are the
        # tables' (no contact since the last write: docs/segments.md); the inputs are the
        # ones just selected on; the planner rules out every crossing, contact and the
        # energy's end. (Not at step 1, which must go through space.step; not straight
        # after a window that ran out, whose end is a boundary.)
        if (
            not window
            and segments
            and not ran_out
            and step > 1
            and not (log.ca_dirty or log.ca_contacts or log.ea_dirty or log.ea_contacts)
        ):
            if not fresh:
                at = position(ca_handle)
                cx = at.x
                cy = at.y
                if ea_moves:
                    at = position(ea_handle)
                    ex = at.x
                    ey = at.y
                fresh = True
            seg_cost = costs[ca_action]
            ca_v = ca_velocity[ca_action]
            ea_v = ea_velocity[ea_action] if ea_moves else (0.0, 0.0)
            window = plan(cx, cy, ca_v[0], ca_v[1], ex, ey, ea_v[0], ea_v[1], MAX_SEGMENT,
                          energy, seg_cost)
        ran_out = False
        # 3. Act.
        if ea_write:
            set_velocity(ea_handle, ea_velocity[ea_action])
        if ca_write:
            set_velocity(ca_handle, ca_velocity[ca_action])
        log.ca_dirty = log.ea_dirty = False
        if window:
            # This step and the certified ones after it, up to the next hold limit (whose
            # step must select: above). No reads, no sensing, no events; the energy charged
            # as the steps below would (repeated subtraction; k * cost where that is exact).
            n = window
            if hold > 0 and hold - ca_held + 1 < n:
                n = hold - ca_held + 1
            if ea_moves and ea_hold > 0 and ea_hold - ea_held + 1 < n:
                n = ea_hold - ea_held + 1
            if check:
                _check_segment(world, sensor, n, step - 1, ca_v, ea_v,
                               (ca_mask, ea_mask, visible), energy, seg_cost)
            else:  # n bare steps, looped in C (~0.1 µs a step less than a for loop)
                _consume(map(raw_step, repeat(handle, n), repeat(1.0, n)))
            if integral_energy:
                energy -= n * seg_cost
            else:
                energy = reduce(sub, repeat(seg_cost, n), energy)
            step += n - 1
            ca_held += n - 1
            if ea_moves:
                ea_held += n - 1
            window -= n
            ran_out = not window
            fresh = False
            continue
        if step > 1:
            raw_step(handle, 1.0)
        else:
            space.step(1.0)
        at = position(ca_handle)
        cx = at.x
        cy = at.y
        if ea_moves:
            at = position(ea_handle)
            ex = at.x
            ey = at.y
        fresh = True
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
            rules.idle_worlds.append(world)
            return TrialResult(
                success=captured,
                steps=step,
                energy_left=energy,
                wall_touches=wall_touches,
                events=tuple(history),
                trajectory=trajectory,
            )


def _check_segment(
    world: World,
    sensor: Sensor,
    k: int,
    step: int,
    ca_velocity: tuple[float, float],
    ea_velocity: tuple[float, float],
    sensed: tuple[int, int, bool],
    energy: float,
    cost: float,
) -> None:
    """Play a planned segment of ``k`` steps one ``space.step`` at a time and raise
    ``SegmentCheckError`` at the first step that changes what the plan said it would not:
    an input of either agent, visibility, a contact or a velocity, or energy ending."""
    ca, ea, log, space = world.ca, world.ea, world.log, world.space
    for j in range(1, k + 1):
        where = f"step {step + j} (segment of {k} after step {step})"
        if tuple(ca.velocity) != ca_velocity or tuple(ea.velocity) != ea_velocity:
            raise SegmentCheckError(f"{where}: velocities {tuple(ca.velocity)}, "
                                    f"{tuple(ea.velocity)}, planned {ca_velocity}, {ea_velocity}")
        if not energy > cost:
            raise SegmentCheckError(f"{where}: energy {energy!r} would end at cost {cost!r}")
        energy = energy - cost
        space.step(1.0)
        cx, cy = ca.position
        ex, ey = ea.position
        now = sensor.sense(cx, cy, ex, ey)
        if now != sensed:
            raise SegmentCheckError(f"{where}: sensed {now}, planned {sensed}, at CA "
                                    f"({cx!r}, {cy!r}), EA ({ex!r}, {ey!r})")
        if (log.captured or log.wall_touches or log.ca_contacts or log.ea_contacts
                or log.ca_dirty or log.ea_dirty):
            raise SegmentCheckError(f"{where}: a contact began or ended, at CA ({cx!r}, {cy!r}),"
                                    f" EA ({ex!r}, {ey!r})")
