"""The environments' trial: ``sim.TrialStepper``'s contract (one step of DESIGN §2 per call,
the actions from the caller, the paper's select rule exposed) on the trial loop's fast path:
Chipmunk's own calls (``sim.World.raw``) instead of pymunk's wrappers and plain attributes
instead of a result object, so that an environment's step costs a few µs, as the issue's
speed goal asks (``benchmarks/env_speed.py``). ``TrialStepper`` stays the plain reference:
tests play both with the same actions and compare them float for float.

Imports neither Gymnasium nor PettingZoo (``experiments/envs.py`` and
``experiments/envs_parallel.py`` do)."""

from __future__ import annotations

import random

from sim import N_ACTIONS, STAY, EscapeStrategy, Event, World, WorldParams, inputs_of
from sim.trial import TrialResult, prepare

__all__ = ["EnvTrial"]


class EnvTrial:
    """One trial, one step at a time, as ``sim.TrialStepper`` plays it.

    ``step(ca_action, ea_action=None)`` plays one time step and returns its reward events;
    the EA plays ``ea_action``, or, when it is None, what its ``EscapeStrategy`` selects with
    ``ea_rng`` when the paper's rule asks (and keeps otherwise). After a step the attributes
    say where things stand: ``steps``, ``energy``, ``ca_inputs``/``ea_inputs`` (bit masks),
    ``visible``, the bodies' centres ``cx, cy, ex, ey``, the step's ``touches`` (new CA-wall
    contacts) and ``ca_action``/``ea_action``, ``captured`` and ``done``; ``ca_must_select``
    and ``ea_must_select`` say whether the paper's rule asks for a selection at the next step.

    >>> import random
    >>> from sim import WorldParams, make_escape_strategy
    >>> params = WorldParams()
    >>> trial = EnvTrial(params, make_escape_strategy("flee", params), random.Random(0))
    >>> trial.step(3), trial.energy, trial.steps, trial.ca_must_select
    ((), 1999.0, 1, False)
    """

    __slots__ = (
        "_ca_body", "_ca_held", "_ca_velocity", "_capture", "_costs", "_e_wall", "_ea_body",
        "_ea_held", "_ea_hold", "_ea_moves", "_ea_velocity", "_hold", "_log", "_lose", "_position",
        "_raw_step", "_see", "_set_velocity", "_space", "_touch", "_world", "ca_action",
        "ca_inputs", "ca_must_select", "captured", "cx", "cy", "done", "ea_action", "ea_inputs",
        "ea_must_select", "ea_rng", "energy", "escape", "ex", "ey", "history", "params",
        "sensor", "steps", "touches", "visible", "wall_touches",
    )

    def __init__(
        self,
        params: WorldParams,
        escape: EscapeStrategy | None = None,
        ea_rng: random.Random | None = None,
    ) -> None:
        self.params = params
        self.escape = escape
        self.ea_rng = ea_rng
        rules = prepare(params)
        self.sensor = rules.sensor
        self._costs = rules.costs
        self._e_wall = rules.e_wall
        self._hold = rules.hold
        # An EA that selects at every step has a hold limit of one step (as in run_trial).
        self._ea_hold = 1 if escape is not None and escape.selects_every_step else rules.hold
        self._ca_velocity = rules.ca_velocity
        # Without a strategy (the caller plays the EA) it moves at the world's speeds.
        self._ea_velocity = escape.velocity_table if escape is not None else rules.ca_velocity
        self._ea_moves = escape is None or escape.uses_inputs
        self._capture, self._see = rules.capture_events, rules.see_events
        self._lose, self._touch = rules.lose_events, rules.touch_event
        self._world = World(params)
        self._start()

    def reset(self, *, ea_rng: random.Random | None = None) -> None:
        """Start the trial again (both bodies at their starts, full energy, no history);
        ``ea_rng`` replaces the EA's random stream."""
        if ea_rng is not None:
            self.ea_rng = ea_rng
        self._world.reset()
        self._start()

    def _start(self) -> None:
        world, params = self._world, self.params
        raw = world.raw()  # new bodies after a reset: new handles
        self._raw_step, self._space = raw.step, raw.space
        self._position, self._set_velocity = raw.position, raw.set_velocity
        self._ca_body, self._ea_body = raw.ca, raw.ea
        self._log = world.log
        self.steps = 0
        self.energy = params.e_ca0
        self.wall_touches = self.touches = 0
        self.history: list[tuple[int, Event]] = []
        self.captured = self.done = False
        self.ca_action = self.ea_action = STAY
        self._ca_held = self._ea_held = 0
        #: Whether the paper's rule asks the agent to select at the next step (its inputs
        #: changed, its hold limit is reached, or it is the first step).
        self.ca_must_select = self.ea_must_select = True
        self.cx, self.cy = params.ca_start
        self.ex, self.ey = params.ea_start
        self.ca_inputs, self.ea_inputs, self.visible = self.sensor.sense(
            self.cx, self.cy, self.ex, self.ey)

    def result(self) -> TrialResult:
        """The trial so far, as ``run_trial`` reports it (without a trajectory)."""
        return TrialResult(success=self.captured, steps=self.steps, energy_left=self.energy,
                           wall_touches=self.wall_touches, events=tuple(self.history))

    def step(self, ca_action: int, ea_action: int | None = None) -> tuple[Event, ...]:
        """Play one step (DESIGN §2, steps 2-5 and 7) and return its reward events."""
        if self.done:
            raise RuntimeError("the trial has ended: call reset() first")
        if ca_action.__class__ is not int or not 0 <= ca_action < N_ACTIONS:
            raise ValueError(f"ca_action = {ca_action!r}: must be an action index 0..16")
        # 2. Select: the CA's by the caller (a new selection restarts its hold count).
        if self.ca_must_select or ca_action != self.ca_action:
            self._ca_held = 0
        self._ca_held += 1
        if ea_action is None:
            ea_action = self._ea_selects()
        elif ea_action.__class__ is not int or not 0 <= ea_action < N_ACTIONS:
            raise ValueError(f"ea_action = {ea_action!r}: must be an action index 0..16")
        else:
            if self.ea_must_select or ea_action != self.ea_action:
                self._ea_held = 0
            self._ea_held += 1
        # 3. Act. A velocity is written when the action changed or a contact may have
        # changed it (as run_trial does; writing the velocity a body has changes nothing).
        log, position = self._log, self._position
        if self._ea_moves and (ea_action != self.ea_action or log.ea_dirty
                               or log.ea_contacts > 0):
            self._set_velocity(self._ea_body, self._ea_velocity[ea_action])
        if ca_action != self.ca_action or log.ca_dirty or log.ca_contacts > 0:
            self._set_velocity(self._ca_body, self._ca_velocity[ca_action])
        log.ca_dirty = log.ea_dirty = False
        self.ca_action = ca_action
        self.ea_action = ea_action
        if self.steps:
            self._raw_step(self._space, 1.0)
        else:  # the first step checks the new bodies' masses (sim.world.RawAccess)
            self._world.space.step(1.0)
        self.steps += 1
        at = position(self._ca_body)
        self.cx = cx = at.x
        self.cy = cy = at.y
        if self._ea_moves:
            at = position(self._ea_body)
            self.ex = at.x
            self.ey = at.y
        # 4. Charge: the action's cost, plus E_- while touching a wall; never below 0.
        cost = self._costs[ca_action]
        if log.ca_contacts > 0:
            cost += self._e_wall
        energy = self.energy
        self.energy = energy = energy - cost if energy > cost else 0.0
        return self._events(cx, cy, energy)

    def _ea_selects(self) -> int:
        """The EA's action by its strategy and the paper's rule (a static EA stays)."""
        escape = self.escape
        if escape is None:
            raise ValueError("ea_action is None and this trial has no EA strategy")
        if not self._ea_moves:
            return STAY
        if self.ea_must_select:
            if self.ea_rng is None:
                raise ValueError("the EA's strategy selects and this trial has no ea_rng")
            self._ea_held = 1
            return escape.select(inputs_of(self.ea_inputs), self.ea_rng)
        self._ea_held += 1
        return self.ea_action

    def _events(self, cx: float, cy: float, energy: float) -> tuple[Event, ...]:
        """5. The step's events in DESIGN §2's order; 7. whether the trial ends (a capture
        wins even when the energy ran out in the same step)."""
        log = self._log
        ca_inputs, ea_inputs, visible = self.sensor.sense(cx, cy, self.ex, self.ey)
        self.ca_must_select = ca_inputs != self.ca_inputs or self._ca_held == self._hold
        self.ea_must_select = ea_inputs != self.ea_inputs or self._ea_held == self._ea_hold
        self.ca_inputs, self.ea_inputs = ca_inputs, ea_inputs
        captured, touches, was_visible = log.captured, log.wall_touches, self.visible
        self.touches = touches
        events: tuple[Event, ...] = ()
        if captured or touches or visible != was_visible:
            if captured:
                events += self._capture
            if visible and not was_visible:
                events += self._see
            if touches:
                log.wall_touches = 0
                self.wall_touches += touches
                if self._touch:
                    events += (Event.WALL_TOUCH,) * touches
            if was_visible and not visible:
                events += self._lose
            self.visible = visible
            if events:
                step = self.steps
                self.history.extend((step, e) for e in events)
        if captured or energy <= 0.0:
            self.captured = captured
            self.done = True
        return events
