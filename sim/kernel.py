"""The trial kernel: docs/design.md §2's step rules written once (select or hold, act, step, charge,
sense, the events in their order, the end), played in segments between decisions
(docs/segments.md). ``run_trial``, the steppable trial (``sim.TrialStepper``) and the
environments all drive ``TrialKernel.play``; nothing else in the project writes a step."""

from __future__ import annotations

import atexit
import functools
import random
import sys
from collections import deque
from collections.abc import Callable, Generator, Iterable
from dataclasses import dataclass, field
from enum import IntEnum
from functools import reduce
from itertools import repeat
from operator import sub
from typing import Any

from sim.actions import STAY, action_cost, velocity_table
from sim.escape import EscapeStrategy
from sim.params import WorldParams
from sim.segments import MAX_SEGMENT, SegmentPlanner
from sim.sensing import Sensor, SensorLayout, inputs_of, make_sensor
from sim.world import Starts, World

__all__ = [
    "NO_LIMIT",
    "Event",
    "SegmentCheckError",
    "TrialKernel",
    "TrialRules",
    "prepare",
    "trial_rules",
]

#: A step number no trial reaches: ``play``'s ``until`` when the driver needs no stop.
NO_LIMIT = sys.maxsize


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


class SegmentCheckError(AssertionError):
    """A step inside a segment changed something the segment planner promised it would not
    (raised only in the check mode, ``run_trial(..., check_segments=True)``)."""


@dataclass(frozen=True)
class TrialRules:
    """What a trial derives from the world's parameters: the same for every trial of a run,
    so it is built once per parameter set (``trial_rules``), not once per trial. Tests build
    their own with ``prepare`` (another sensor layout) or ``dataclasses.replace`` (a counting
    planner) and pass it to ``run_trial(..., rules=...)``."""

    params: WorldParams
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
    touch_event: bool  # a wall-touch event when a CA-wall contact begins
    #: ``sim.detect_trigger = "enter"``: a detect event every time the EA comes within Vr
    #: (else only the first time in the trial).
    detect_every: bool = True
    #: ``sim.wall_touch_trigger = "per_step"``: a wall-touch event at every step in contact.
    touch_each: bool = False
    #: Worlds of finished trials, to be reset and reused (``World.reset``): a new World
    #: costs ~150 µs, a reset one ~30. A stack, so threads never share a world.
    idle_worlds: list[World] = field(default_factory=list, compare=False, repr=False)

    def world(self, starts: Starts | None = None) -> World:
        """An idle world reset, or a new one, the bodies at ``starts`` (default: the fixed
        ones)."""
        if self.idle_worlds:
            world = self.idle_worlds.pop()
            world.reset(starts)
            return world
        return World(self.params, starts=starts)


def prepare(params: WorldParams, layout: SensorLayout | None = None) -> TrialRules:
    """The per-run tables for ``params`` and a sensor layout (by default the configured one,
    ``params.sensor_layout``)."""
    sensor = make_sensor(params, layout)
    energies = (params.e_ca0, params.e_run, params.e_walk, params.e_tired, params.e_wall)
    return TrialRules(
        params=params,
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
        touch_event=params.reward_wall_touch and params.wall_touch_trigger == "begin",
        detect_every=params.detect_trigger == "enter",
        touch_each=params.reward_wall_touch and params.wall_touch_trigger == "per_step",
    )


@functools.lru_cache(maxsize=32)
def trial_rules(params: WorldParams) -> TrialRules:
    """``prepare(params)``, once per parameter set (frozen, so it can key the cache)."""
    return prepare(params)


# The cached rules' idle worlds are freed while the interpreter is whole: left to its final
# teardown, pymunk's cleanup calls back into a cffi module already torn down (cffi 2 prints
# 'extern "Python": function ... called, but @ffi.def_extern() was not called' per shape).
atexit.register(trial_rules.cache_clear)


#: What a driver sends ``play`` at a hand-back: the CA's action, the EA's (-1: its strategy's,
#: by the paper's rule) and the step number after which to hand back at the latest.
Command = tuple[int, int, int]


class TrialKernel:
    """One trial's state, and ``play``, the generator that plays it.

    The attributes say where the trial stands whenever ``play`` has handed control back (and
    when it has ended): ``steps``, ``energy``, the centres ``cx, cy, ex, ey``, the input masks
    ``ca_inputs``/``ea_inputs``, ``visible``, ``first_seen`` (the step at which the CA first
    had the EA within Vr, 0 if at the start, -1 not yet), the actions of the last step,
    ``wall_touches`` and ``history`` (the reward events as (step, event)) so far,
    ``captured``, ``done``, and ``ca_must_select``/``ea_must_select`` (the paper's rule asks
    that agent to select at the next step: its inputs changed, its hold limit is reached, or
    it is the first step).
    """

    __slots__ = (
        "ca_action", "ca_inputs", "ca_must_select", "captured", "cx", "cy", "done", "ea_action",
        "ea_inputs", "ea_must_select", "ea_rng", "energy", "escape", "ex", "ey", "first_seen",
        "history",
        "rules", "steps", "visible", "wall_touches", "world",
    )

    def __init__(self, rules: TrialRules, world: World, escape: EscapeStrategy | None,
                 ea_rng: random.Random | None) -> None:
        """A trial at its start in ``world`` (fresh or reset); ``escape`` None: the driver
        plays the EA (at the world's walk and run speeds)."""
        self.rules, self.world, self.escape, self.ea_rng = rules, world, escape, ea_rng
        params = rules.params
        self.steps = 0
        self.energy = params.e_ca0
        (self.cx, self.cy), (self.ex, self.ey) = world.starts
        self.ca_inputs, self.ea_inputs, self.visible = rules.sensor.sense(
            self.cx, self.cy, self.ex, self.ey)
        self.first_seen = 0 if self.visible else -1
        self.ca_action = self.ea_action = STAY  # both bodies start at rest
        self.wall_touches = 0
        self.history: list[tuple[int, Event]] = []
        self.captured = self.done = False
        self.ca_must_select = self.ea_must_select = True  # the first step always selects

    def play(  # noqa: C901 - the hot loop, inlined on purpose (docs/segments.md, "The kernel")
        self,
        select: Callable[[tuple[int, ...]], int] | None,
        reward: Callable[[tuple[Event, ...]], object],
        *,
        segments: bool,
        check: bool = False,
    ) -> Generator[None, Command, None]:
        """Play the trial; a generator that hands control back at the driver's decisions.

        ``select`` (a ``Policy``'s) picks the CA's action whenever the paper's rule asks:
        then ``play`` never hands back and runs to the trial's end. With ``select`` None the
        driver decides: ``play`` hands back (yields) before the first step, at every step
        where the rule asks the CA to select, and after the step numbered ``until``; the
        driver sends ``(ca_action, ea_action, until)`` (``Command``) and may change the CA's
        action at any hand-back (that restarts its hold count, as a selection does). It
        hands back once more when the trial ends (``done``), with or without ``select``.
        ``reward`` gets the reward events of every step that has any, in order.

        With ``segments``, runs of steps in which nothing can change run as bare
        ``cpSpaceStep`` calls (``sim.segments``); the trial is the same, float for float.
        ``check`` plays every segment step by step and raises ``SegmentCheckError`` where it
        differs from the plan.

        One function on purpose: STYLE habit 4, a call per step costs about as much as the
        step (benchmarks/step_speed.py); the CA and EA blocks are the same code inlined.
        """
        rules, world, escape = self.rules, self.world, self.escape
        space, log = world.space, world.log
        sensor, costs, hold, e_wall = rules.sensor, rules.costs, rules.hold, rules.e_wall
        if escape is None:  # the driver plays the EA at the world's speeds
            ea_select = None
            ea_moves, ea_hold, ea_velocity = True, hold, rules.ca_velocity
        else:
            ea_select = escape.select
            ea_moves = escape.uses_inputs
            # An EA that selects at every step has a hold limit of one step.
            ea_hold = 1 if escape.selects_every_step else hold
            ea_velocity = escape.velocity_table
        ea_rng = self.ea_rng
        ca_velocity = rules.ca_velocity
        capture_events, see_events = rules.capture_events, rules.see_events
        lose_events, touch_event = rules.lose_events, rules.touch_event
        detect_every, touch_each = rules.detect_every, rules.touch_each
        first_seen = self.first_seen
        plan = rules.planner.plan
        integral_energy = rules.integral_energy
        raw = world.raw()
        raw_step, handle, position = raw.step, raw.space, raw.position
        set_velocity, ca_handle, ea_handle = raw.set_velocity, raw.ca, raw.ea
        history = self.history
        driven = select is None

        energy = self.energy
        cx, cy, ex, ey = self.cx, self.cy, self.ex, self.ey
        ca_mask, ea_mask, visible = self.ca_inputs, self.ea_inputs, self.visible
        prev_ca_mask = prev_ea_mask = -1  # the first step always selects
        ca_action = ea_action = STAY
        ca_next, ea_next, until = STAY, -1, NO_LIMIT  # the driver's last command
        ca_held = ea_held = 0
        wall_touches = 0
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
            ca_must = ca_mask != prev_ca_mask or ca_held == hold
            if step >= until or (driven and ca_must):
                # Hand back: the state as it stands, then the driver's next command.
                if not fresh:
                    at = position(ca_handle)
                    cx = at.x
                    cy = at.y
                    if ea_moves:
                        at = position(ea_handle)
                        ex = at.x
                        ey = at.y
                    fresh = True
                self.steps, self.energy, self.wall_touches = step, energy, wall_touches
                self.cx, self.cy, self.ex, self.ey = cx, cy, ex, ey
                self.ca_inputs, self.ea_inputs, self.visible = ca_mask, ea_mask, visible
                self.first_seen = first_seen
                self.ca_action, self.ea_action = ca_action, ea_action
                self.ca_must_select = ca_must
                self.ea_must_select = ea_mask != prev_ea_mask or ea_held == ea_hold
                ca_next, ea_next, until = yield
                # A driver's change that the rule did not ask for is a selection too (it
                # restarts the hold count): forced here, so the loop below pays nothing for it.
                if ca_next != ca_action:
                    ca_must = True
                if 0 <= ea_next != ea_action:
                    prev_ea_mask = -1
            step += 1
            # 1-2. Sense (masks from the last positions) and select, or hold. The CA block and
            # the EA block are deliberately the same code, one inline copy per agent.
            ca_write = log.ca_dirty or log.ca_contacts > 0
            if ca_must:
                action = ca_next if driven else select(inputs_of(ca_mask))  # type: ignore[misc]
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
                    # (A driver sends -1 only when the EA has a strategy: TrialStepper checks.)
                    action = (ea_select(inputs_of(ea_mask), ea_rng)  # type: ignore[misc,arg-type]
                              if ea_next < 0 else ea_next)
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
                segments
                and not window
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
                # step must select: above) or the driver's stop. No reads, no sensing, no
                # events; the energy charged as the steps below would (repeated subtraction;
                # k * cost where that is exact).
                n = window
                if hold > 0 and hold - ca_held + 1 < n:
                    n = hold - ca_held + 1
                if ea_moves and ea_hold > 0 and ea_hold - ea_held + 1 < n:
                    n = ea_hold - ea_held + 1
                if until - step + 1 < n:
                    n = until - step + 1
                if check:
                    check_segment(world, sensor, n, step - 1, ca_v, ea_v,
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
                if (not ran_out or step >= until or ca_held == hold
                        or (ea_moves and ea_held == ea_hold)):
                    continue
                # The window ran out at a boundary: the next step must go through Python, and
                # nobody selects or writes at it (the masks, the contacts and the velocities
                # are as certified, no hold limit and no stop is due), so the top of the loop
                # would only count it. Counted here and played below, saving that pass.
                step += 1
                ca_held += 1
                if ea_moves:
                    ea_held += 1
                ran_out = False
                raw_step(handle, 1.0)
            elif step > 1:
                raw_step(handle, 1.0)
            else:  # the first step checks the new bodies' masses (sim.world.RawAccess)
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
            if captured or touches or now_visible != visible or (touch_each and log.ca_contacts):
                if captured:
                    events += capture_events
                if now_visible and not visible:
                    if first_seen < 0:
                        first_seen = step
                        events += see_events
                    elif detect_every:
                        events += see_events
                if touches:
                    wall_touches += touches
                    if touch_event:
                        events += (Event.WALL_TOUCH,) * touches
                    log.wall_touches = 0
                if touch_each and log.ca_contacts > 0:
                    events += (Event.WALL_TOUCH,)
                if visible and not now_visible:
                    events += lose_events
                visible = now_visible
            # 6. Reward: one call with all of this step's events.
            if events:
                reward(events)
                history.extend((step, e) for e in events)
            # 7. End: a capture wins even when the energy ran out in the same step.
            if captured or energy <= 0.0:
                self.steps, self.energy, self.wall_touches = step, energy, wall_touches
                self.cx, self.cy, self.ex, self.ey = cx, cy, ex, ey
                self.ca_inputs, self.ea_inputs, self.visible = ca_mask, ea_mask, visible
                self.first_seen = first_seen
                self.ca_action, self.ea_action = ca_action, ea_action
                self.ca_must_select = self.ea_must_select = False
                self.captured = captured
                self.done = True
                yield  # the last hand-back: the trial is over (a driver sends nothing more)
                return


#: Runs an iterator to its end, keeping nothing.
_consume: Callable[[Iterable[Any]], None] = deque(maxlen=0).extend


def check_segment(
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
